extends: warehouse_loop
route:
  max_speed: 99
