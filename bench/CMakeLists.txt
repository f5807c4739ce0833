# placeholder until the benchmark targets land
