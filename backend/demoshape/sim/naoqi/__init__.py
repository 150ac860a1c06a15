"""A simulated Pepper over qi messaging: the NAOqi services of a real robot, on the simulator."""
