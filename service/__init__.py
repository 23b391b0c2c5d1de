"""auv-npc guidance service: the NN predictive controller and the MAVLink shell around it."""
