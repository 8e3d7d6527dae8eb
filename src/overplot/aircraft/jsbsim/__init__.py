"""JSBSim's aircraft behind overplot's aircraft interface, and flown by their own flight-control
systems (docs/jsbsim.md): ``fdm`` (loading, silencing, properties, running without advancing
time), ``mapping`` (overplot's states, controls and channels to JSBSim properties and back),
``trim`` (JSBSim's trim; linearization by central differences), ``adapter`` (``JSBSimAircraft``,
the bare airframe as an ``AircraftModel``) and ``flight`` (the aircraft flown by its FCS)."""
