extends: cycle_a
