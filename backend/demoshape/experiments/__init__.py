"""Research drivers: simulated studies, BC experiment and training, paper replay, robot trials."""
