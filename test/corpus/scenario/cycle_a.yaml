extends: cycle_b
