"""sim3d: a 3D, physics-backed test bench for reactive fixed-wing MAV obstacle avoidance.

Importing the package has no side effects and pulls in no heavy dependency; each stage lives in
its own module (see docs/architecture.md for the data flow).
"""

__version__ = "0.1.0"
