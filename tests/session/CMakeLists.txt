# tests of session/
