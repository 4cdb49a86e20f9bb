"""cosim: co-simulation of the teleoperation system (not implemented yet, see README)."""
