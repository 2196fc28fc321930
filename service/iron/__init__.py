"""TEO irons: the iron mode and its recording."""
