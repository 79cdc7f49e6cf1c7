"""The simulated rig: a plant, servo loops and the ACR-View host logger (pipeline simulate)."""
