"""The Kawada HIRO's stub driver (paper A's robot): the backend contract in hrpsys' terms, up to the hardware.

- :mod:`.config`: the robot's configuration (hironx's joint groups, the safe and initial poses, the
  suction's I/O pins, the head camera), with its sources;
- :mod:`.transport`: the hrpsys calls the driver makes (:class:`~.transport.HiroTransport`) and the
  shipped fake controller (:class:`~.transport.FakeHrpsys`);
- :mod:`.driver`: :class:`~.driver.HiroDriver`, and the table of what each contract call stands for;
- :mod:`.factory`: the ``hiro`` entry point and its options.
"""
