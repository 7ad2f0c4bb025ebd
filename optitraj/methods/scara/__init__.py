"""Paper 003 SCARA lab: synchronized minimum-time quintics, multipoint with/without stop, tracking."""
