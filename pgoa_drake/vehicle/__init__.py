"""Vehicle models: Eq 1-3 kinematics, Nomoto steering, and a REMUS-class 3-DOF manoeuvring model."""
