"""The robot: DH rows or URDF, shells, the Pinocchio model, kinematics, its files."""
