"""JSBSim's aircraft behind overplot's aircraft interface, and flown by their own flight-control
systems (docs/jsbsim.md)."""
