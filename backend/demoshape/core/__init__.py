"""The method of the paper (§III), in plain numpy/scipy: binning, targets, teacher, reward.

Import the modules themselves (``demoshape.core.binning``, ``.targets``, ``.teacher``,
``.reward``, ...): the package loads none of them, so that a light one such as
``demoshape.core.trajectory`` comes without scipy.
"""
