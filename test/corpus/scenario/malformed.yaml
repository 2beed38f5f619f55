extends: warehouse_loop
route: {max_speed: 0.8
