"""TEO paints a wall with a person: the paint mode, its collaborator messages and its recording."""
