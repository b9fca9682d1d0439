"""Maps: occupancy grids (map_server format) and the garbage map."""
