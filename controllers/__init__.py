"""On-board flight software: signal conditioning, PIDs, logic controller, waypoint autopilot.

Installed as ``sim3d.controllers``. It imports numpy and filterpy only, never the simulator:
it receives measurements and attitude and returns a roll command, so the same code could fly
a real MAV.
"""
