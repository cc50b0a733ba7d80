# tests of vehicle/
