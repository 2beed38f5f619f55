extends: warehouse_loop
route:
  max_sped: 0.8
