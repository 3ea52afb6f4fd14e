"""The Kinova MICO2's stub driver (paper B's robot): the backend contract in kinova-ros' terms, up to the hardware.

- :mod:`.config`: the robot's configuration (kinova-ros' names and the name map, its actions and
  topics, the gripper's turns, the arm's own home), with its sources;
- :mod:`.transport`: the kinova-ros goals and topics the driver uses (:class:`~.transport.Mico2Transport`)
  and the shipped fake controller (:class:`~.transport.FakeKinova`);
- :mod:`.driver`: :class:`~.driver.Mico2Driver`, and the table of what each contract call stands for;
- :mod:`.factory`: the ``mico2`` entry point and its options.
"""
