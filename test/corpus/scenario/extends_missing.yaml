extends: no_such_warehouse
