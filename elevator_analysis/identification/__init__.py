"""Identification of an elevator from its own ride logs (docs: theory/identification).

- :mod:`.logs`: :class:`RideLog`, :func:`read_log`, a logged ride checked on reading;
- :mod:`.model`: the coupled plant as CasADi functions of its parameters;
- :mod:`.fit`: :func:`identify`, the time-domain fit by multiple shooting (IPOPT);
- :mod:`.result`: :class:`Identification`, its result;
- :mod:`.frequency`: :func:`identify_frequency`, the frequency response and the model fitted
  to it.
"""
