"""auv-npc SITL: the INFANTE vehicle model, the link model and an ArduSub-like MAVLink endpoint."""
