"""What TEO's CGDA modes (paint, iron) share: the online OET loop and its recording."""
