# tests of cab_io/
