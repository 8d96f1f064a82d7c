"""The machinery every learning method shares, kept out of the update rules' way.

- :mod:`rlbook.engine.episodes`: the lockstep loop of independent runs (:class:`Episodes`).
- :mod:`rlbook.engine.learn`: a learning call's setup, epsilon-greedy behaviour over runs,
  lockstep tables (``Q[run, s, a]``).
- :mod:`rlbook.engine.traces`: eligibility traces kept scaled.
- :mod:`rlbook.engine.prediction`: the loop of the prediction methods.

Nothing here is an algorithm: the update rules live in :mod:`rlbook.td`, :mod:`rlbook.mc`
and :mod:`rlbook.bandits`, and their plain single-run versions in :mod:`rlbook.reference`.
"""
