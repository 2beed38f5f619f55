# the map will come later
