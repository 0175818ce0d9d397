"""The runtime built on the paper's equations: the navigator and the rules around it.

scan_processing (a scan to obstacle circles) -> avoidance / family (which target and (N, a))
-> navigator (the law, regulation, speeds, limits) -> safety (the last word). The supervisor
holds the rules a node needs around the navigator (timing, staleness, goals).
"""
