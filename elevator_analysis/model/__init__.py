"""The elevator as a mechanical system: its parameters, the plant models and their analysis.

- ``params``: ``ElevatorParams``, frozen and validated; rope stiffness and damping at a position.
- ``plant``: ``paper_model``, ``coupled_model`` (``control.StateSpace``) and the sampled plant
  (exact zero-order hold, stiffness following the car; its step is a compiled kernel).
- ``analysis`` (and ``_modal``): modes, Bode, pole-zero and the rope-resonance map.
"""
