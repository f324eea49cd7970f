"""MuJoCo simulation of the HKD-MPC controller."""
