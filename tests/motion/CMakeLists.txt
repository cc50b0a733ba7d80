# tests of motion/
