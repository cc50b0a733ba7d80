# cab_io: filled in by its issue
