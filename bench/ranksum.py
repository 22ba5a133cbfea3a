"""The two-sided Wilcoxon rank-sum test of `agripath compare` (normal approximation with
tie and continuity corrections, crates/agripath-optim/src/stats.rs), for the bench scripts.
Standard library only."""
import math


def rank_sum_p(a, b):
    """Two-sided p of samples a and b, and z (negative when a tends to be smaller)."""
    n1, n2 = len(a), len(b)
    allv = sorted([(v, True) for v in a] + [(v, False) for v in b], key=lambda x: x[0])
    rank_a, ties, i = 0.0, 0.0, 0
    while i < len(allv):
        j = i
        while j + 1 < len(allv) and allv[j + 1][0] == allv[i][0]:
            j += 1
        avg = (i + j) / 2 + 1
        t = j - i + 1
        ties += t ** 3 - t
        rank_a += sum(1 for x in allv[i:j + 1] if x[1]) * avg
        i = j + 1
    u = rank_a - n1 * (n1 + 1) / 2
    n = n1 + n2
    var = n1 * n2 / 12 * ((n + 1) - ties / (n * (n - 1)))
    if var <= 0:
        return 1.0, 0.0
    diff = u - n1 * n2 / 2
    corrected = math.copysign(max(abs(diff) - 0.5, 0.0), diff)
    z = corrected / math.sqrt(var)
    return min(math.erfc(abs(z) / math.sqrt(2)), 1.0), z
