"""Statistics for comparing methods over seeds (issue 12, "The study"; issue 11, item 6).

The paper reports five runs per configuration and no test (§V).  A comparison of
methods (the future work of §VII) needs the statistics that a reviewer of an
evolutionary-computation paper expects, over 15 or more seeds per method and task:

* a success rate with its 95 % **Wilson score interval** (:func:`wilson_interval`,
  :class:`SuccessRate`);
* the **median and interquartile range** of the final best fitness (:func:`median_iqr`);
* the **evaluations needed to first reach the light**, where "never" stays "never"
  (:func:`first_success`, :func:`median_first_success`);
* the two-sided **Mann-Whitney U** test against a reference method
  (:func:`mann_whitney`), its p-values corrected for multiple comparisons with
  **Holm's** step-down method (:func:`holm`), and the **Vargha-Delaney A12** effect
  size (:func:`vargha_delaney_a12`), named in words by Vargha and Delaney's
  thresholds (:func:`a12_magnitude`);
* for yes/no outcomes of runs, **Fisher's exact test** with the sample odds ratio
  (:func:`fisher_exact`) and its exact **power** (:func:`fisher_power`); for runs
  paired by a common seed, **McNemar's** exact test (:func:`mcnemar`) and the
  **Wilcoxon signed-rank** test (:func:`wilcoxon_signed_rank`);
* anytime performance: the **expected running time** (ERT, :func:`ert`) with a
  seeded bootstrap interval (:func:`ert_interval`), and the fixed-target **ECDF**
  of first-success counts (:func:`success_ecdf`).

Arcuri and Briand, "A practical guide for using statistical tests to assess
randomized algorithms in software engineering" (ICSE 2011), recommend exactly this
set for randomized algorithms: Mann-Whitney U rather than a t-test (no normality
assumed), A12 as the effect size, and Holm's correction when one method is compared
with several.

Everything here is a pure function of its arguments (NumPy and ``scipy.stats``); the
one random procedure, the bootstrap of :func:`ert_interval`, draws from the generator
it is given.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: ``scipy.stats.norm.ppf(0.975)`` to the bit: the z of a 95 % interval.  scipy (0.6 s
#: to import) is imported only for other confidences and for the tests (:func:`_scipy_stats`).
Z_95 = 1.959963984540054


def _scipy_stats() -> Any:
    """``scipy.stats``, imported on first use: a process that needs one 95 % Wilson
    interval (every run's summary) does not pay its 0.6 s import."""
    from scipy import stats  # type: ignore[import-untyped]  # (no stubs shipped)

    return stats

__all__ = [
    "A12_LARGE",
    "A12_MEDIUM",
    "A12_SMALL",
    "SuccessRate",
    "a12_magnitude",
    "ert",
    "ert_interval",
    "first_success",
    "fisher_exact",
    "fisher_power",
    "holm",
    "mann_whitney",
    "mcnemar",
    "success_ecdf",
    "wilcoxon_signed_rank",
    "median_first_success",
    "median_iqr",
    "vargha_delaney_a12",
    "wilson_interval",
]


def _sample(values: Iterable[float], name: str) -> np.ndarray:
    """``values`` as a non-empty 1-D float64 array without NaN (ValueError otherwise)."""
    array = np.asarray(values if isinstance(values, np.ndarray) else list(values), dtype=np.float64)
    if array.ndim != 1:
        raise ValueError(f"{name} must be a 1-D sequence of numbers, got shape {array.shape}")
    if array.size == 0:
        raise ValueError(f"{name} is empty")
    if np.isnan(array).any():
        raise ValueError(f"{name} holds NaN")
    return array


# ---------------------------------------------------------------- success rates
def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval for a binomial proportion ``successes / trials``.

    Wilson, "Probable inference, the law of succession, and statistical inference",
    J. Am. Stat. Assoc. 22 (1927) 209-212.  With ``p = successes / trials``, ``n =
    trials`` and ``z`` the standard normal quantile at ``1 - (1 - confidence) / 2``::

        centre = (p + z^2 / 2n) / (1 + z^2 / n)
        half   = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / 4n^2)

    It is the set of proportions that a two-sided score test at this level does not
    reject.  Unlike the normal (Wald) interval ``p +- z sqrt(p(1-p)/n)`` it stays
    inside [0, 1], is not empty at 0/n or n/n, and keeps close to its nominal
    coverage for the small n of a study (15 seeds); Brown, Cai and DasGupta,
    "Interval estimation for a binomial proportion", Statistical Science 16 (2001)
    101-133, recommend it for n < 40.

    Args:
        successes: runs (or trials) that succeeded, 0..``trials``.
        trials: runs in all, at least 1.
        confidence: the coverage, strictly between 0 and 1 (0.95: a 95 % interval).

    Returns:
        ``(low, high)`` as proportions in [0, 1]; ``low`` is exactly 0.0 when
        ``successes == 0`` and ``high`` exactly 1.0 when ``successes == trials``.

    Raises:
        ValueError: ``trials < 1``, ``successes`` outside 0..``trials``, or
            ``confidence`` outside (0, 1).
    """
    if isinstance(successes, bool) or isinstance(trials, bool) or not (
        isinstance(successes, (int, np.integer)) and isinstance(trials, (int, np.integer))
    ):
        raise ValueError(f"successes and trials must be whole numbers, got {successes!r} and {trials!r}")
    if trials < 1:
        raise ValueError(f"trials must be at least 1, got {trials}")
    if not 0 <= successes <= trials:
        raise ValueError(f"successes must be in 0..{trials}, got {successes}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be strictly between 0 and 1, got {confidence}")
    q = 1.0 - (1.0 - confidence) / 2.0
    if q == 1.0 - (1.0 - 0.95) / 2.0:
        z = Z_95
    else:
        z = float(_scipy_stats().norm.ppf(q))
    n = float(trials)
    p = successes / n
    z2n = z * z / n
    centre = (p + z2n / 2.0) / (1.0 + z2n)
    half = z / (1.0 + z2n) * math.sqrt(p * (1.0 - p) / n + z2n / (4.0 * n))
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return low, high


@dataclass(frozen=True, slots=True)
class SuccessRate:
    """A success rate with its Wilson score interval (:func:`wilson_interval`).

    Build it with :meth:`of` (or :meth:`of_flags`); the fields are proportions in
    [0, 1], not percents.

    Attributes:
        successes: runs that succeeded (e.g. reached the light, ``docs/model.md`` item 19).
        trials: runs in all.
        rate: ``successes / trials``.
        low: lower end of the interval.
        high: upper end of the interval.
        confidence: the interval's coverage (0.95 by default).
    """

    successes: int
    trials: int
    rate: float
    low: float
    high: float
    confidence: float = 0.95

    def __post_init__(self) -> None:
        low, high = wilson_interval(self.successes, self.trials, self.confidence)
        if (self.rate, self.low, self.high) != (self.successes / self.trials, low, high):
            raise ValueError(
                f"rate {self.rate} and interval {self.low}..{self.high} are not those of "
                f"{self.successes}/{self.trials} at {self.confidence}; build it with SuccessRate.of"
            )

    @classmethod
    def of(cls, successes: int, trials: int, confidence: float = 0.95) -> SuccessRate:
        """The record of ``successes`` out of ``trials`` (ValueError as :func:`wilson_interval`)."""
        low, high = wilson_interval(successes, trials, confidence)
        return cls(int(successes), int(trials), successes / trials, low, high, confidence)

    @classmethod
    def of_flags(cls, flags: Iterable[bool], confidence: float = 0.95) -> SuccessRate:
        """The record of a run of yes/no outcomes, one per trial (True: success)."""
        outcomes = [bool(f) for f in flags]
        return cls.of(sum(outcomes), len(outcomes), confidence)

    def text(self) -> str:
        """One line for a report, in whole percents: ``"7/15 (47 %, 95 % CI 25-70 %)"``."""
        return (
            f"{self.successes}/{self.trials} ({_percent(self.rate)} %, "
            f"{_percent(self.confidence, exact=True)} % CI {_percent(self.low)}-{_percent(self.high)} %)"
        )


    def cell(self) -> str:
        """A table cell without commas: ``"7/15 (25-70 %)"``, the interval at :attr:`confidence`."""
        return f"{self.successes}/{self.trials} ({_percent(self.low)}-{_percent(self.high)} %)"


def _percent(proportion: float, exact: bool = False) -> str:
    """A proportion as whole percents (``exact``: as many digits as it has, e.g. 99.9)."""
    return f"{proportion * 100:g}" if exact else f"{proportion * 100:.0f}"


# ---------------------------------------------------------------- distributions
def median_iqr(values: Iterable[float]) -> tuple[float, float, float]:
    """The median and the first and third quartiles of a sample.

    Quartiles by linear interpolation between order statistics (Hyndman and Fan,
    "Sample quantiles in statistical packages", Am. Stat. 50 (1996) 361-365, type 7;
    NumPy's and R's default): the q-quantile of ``x_(1) <= ... <= x_(n)`` lies at
    position ``1 + (n - 1) q``.  So ``[1, 2, 3, 4]`` gives ``(2.5, 1.75, 3.25)``.
    The interquartile range is ``q3 - q1``.

    Args:
        values: the sample (for example each seed's final best fitness, Equation (1)
            units), at least one number, no NaN.

    Returns:
        ``(median, q1, q3)``.
    """
    sample = _sample(values, "values")
    q1, median, q3 = np.quantile(sample, [0.25, 0.5, 0.75])
    return float(median), float(q1), float(q3)


def vargha_delaney_a12(a: Iterable[float], b: Iterable[float]) -> float:
    """The Vargha-Delaney A12 effect size: P(X > Y) + P(X = Y) / 2.

    X is a random value of ``a`` and Y one of ``b``, so A12 is the share of the
    ``len(a) * len(b)`` pairs in which ``a``'s value is larger, ties counting half.
    0.5 means no difference; 1.0 means every value of ``a`` beats every value of
    ``b``.  Vargha and Delaney, "A critique and improvement of the CL common language
    effect size statistics of McGraw and Wong", J. Educ. Behav. Stat. 25 (2000)
    101-132.  It equals ``U_a / (n_a n_b)``, with ``U_a`` the Mann-Whitney statistic
    of ``a`` (:func:`scipy.stats.mannwhitneyu`'s ``statistic``).  Vargha and Delaney
    call 0.56, 0.64 and 0.71 (and their mirror images below 0.5) small, medium and
    large effects.

    Args:
        a: the first sample (larger is better, e.g. final best fitness).
        b: the second sample.

    Returns:
        A12 in [0, 1].
    """
    x = _sample(a, "a")
    y = np.sort(_sample(b, "b"))
    below = np.searchsorted(y, x, side="left")  # values of b smaller than each value of a
    at_or_below = np.searchsorted(y, x, side="right")
    # twice the count of wins plus ties: whole numbers, so the sum is exact
    twice_wins = int(np.sum(below + at_or_below))
    return twice_wins / (2.0 * x.size * y.size)


def mann_whitney(a: Iterable[float], b: Iterable[float]) -> float:
    """The two-sided Mann-Whitney U test's p-value for "``a`` and ``b`` differ".

    Mann and Whitney, "On a test of whether one of two random variables is
    stochastically larger than the other", Ann. Math. Stat. 18 (1947) 50-60.  It
    uses ranks only, so it assumes no distribution of fitness.  Computed by
    :func:`scipy.stats.mannwhitneyu` with ``alternative="two-sided"`` and its default
    method (exact for small samples without ties, else the normal approximation with
    the tie correction and the continuity correction).

    When every value of both samples is the same (e.g. every run of two methods ends
    at the maximal fitness 180,000), the ranks carry no information and the tie-
    corrected variance is 0.  The continuity correction then makes the statistic
    ``-0.5 / 0 = -inf`` and the p-value 1.0 (no evidence of a difference); without
    the correction it would be ``0 / 0``, NaN.  ``tests/test_stats.py`` pins the 1.0.

    Args:
        a: the first sample.
        b: the second sample.

    Returns:
        the p-value in [0, 1].
    """
    return float(_scipy_stats().mannwhitneyu(_sample(a, "a"), _sample(b, "b"), alternative="two-sided").pvalue)


def holm(pvalues: Iterable[float]) -> list[float]:
    """Holm's step-down adjustment of p-values for multiple comparisons.

    Holm, "A simple sequentially rejective multiple test procedure", Scand. J. Stat.
    6 (1979) 65-70.  With the m p-values sorted, ``p_(1) <= ... <= p_(m)``, the
    adjusted value of ``p_(i)`` is ``max_{j <= i} min(1, (m - j + 1) p_(j))``: the
    smallest is multiplied by m, the next by m - 1, ..., the largest by 1, then
    made non-decreasing in that order and capped at 1.  Rejecting where the
    adjusted value is at most alpha controls the family-wise error rate at alpha,
    and never rejects less than Bonferroni's correction.  Example: ``[0.01, 0.04,
    0.03]`` gives ``[0.03, 0.06, 0.06]``.

    Args:
        pvalues: the raw p-values, each in [0, 1], in any order.

    Returns:
        the adjusted p-values in the order given (an empty list for none).
    """
    raw = np.asarray(list(pvalues), dtype=np.float64)
    if raw.size == 0:
        return []
    if raw.ndim != 1 or np.isnan(raw).any() or (raw < 0.0).any() or (raw > 1.0).any():
        raise ValueError(f"p-values must be numbers in [0, 1], got {raw.tolist()}")
    m = raw.size
    order = np.argsort(raw, kind="stable")
    multipliers = np.arange(m, 0, -1, dtype=np.float64)  # m, m - 1, ..., 1
    stepped = np.maximum.accumulate(np.minimum(1.0, multipliers * raw[order]))
    adjusted = np.empty(m, dtype=np.float64)
    adjusted[order] = stepped
    return [float(p) for p in adjusted]


# ---------------------------------------------------------------- first success
def first_success(
    reached: Sequence[bool] | np.ndarray, evaluations: Sequence[int] | np.ndarray | None = None
) -> int | None:
    """The evaluations a run needed to first reach the light; ``None`` for never.

    A run's log (``log.csv``, one :class:`cga.methods.ga.GenerationRecord` a row) has one
    row per generation with the columns ``best_reached`` (did the generation's best
    program reach the light, ``docs/model.md`` item 19) and ``evaluations``
    (evaluations spent so far: the population, 64 in §IV.B, per generation).  The answer is the ``evaluations``
    of the first row whose flag is set: the budget at which the method first had a
    program that reaches the light, to the resolution of the log's rows.  A method
    that logs every evaluation (random search) passes its flags alone; row ``i``
    then counts ``i + 1`` evaluations.

    Args:
        reached: one flag per row, True where the light was reached.
        evaluations: the evaluations spent when each row was logged: positive,
            increasing, as many as ``reached``; ``None`` for one evaluation per row.

    Returns:
        the evaluations at the first success, or ``None`` when no row succeeded
        ("never", which :func:`median_first_success` counts as larger than any number).
    """
    flags = np.asarray(reached, dtype=bool)
    if flags.ndim != 1:
        raise ValueError(f"reached must be a 1-D sequence of flags, got shape {flags.shape}")
    if evaluations is None:
        counts = np.arange(1, flags.size + 1, dtype=np.int64)
    else:
        counts = np.asarray(evaluations)
        if counts.shape != flags.shape:
            raise ValueError(f"evaluations has {counts.size} rows and reached {flags.size}")
        if counts.size and (
            not np.issubdtype(counts.dtype, np.integer) or counts[0] < 1 or (np.diff(counts) <= 0).any()
        ):
            raise ValueError("evaluations must be positive whole numbers that increase row by row")
    hits = np.flatnonzero(flags)
    return int(counts[hits[0]]) if hits.size else None


def median_first_success(values: Iterable[int | None]) -> float | None:
    """The median of first-success counts (:func:`first_success`), "never" included.

    ``None`` (never) ranks above every number, so it is not dropped and does not
    make the median look better than it is: with 15 seeds of which 8 never succeed,
    the median is "never" (``None``).  For an even count the median is the mean of
    the two middle values, and "never" when either of them is.

    Args:
        values: one count per run, ``None`` for a run that never succeeded; at
            least one.

    Returns:
        the median count of evaluations, or ``None`` when it is "never".
    """
    runs = list(values)
    if not runs:
        raise ValueError("values is empty")
    numbers = sorted(float(v) for v in runs if v is not None)
    if any(math.isnan(v) for v in numbers):
        raise ValueError("values holds NaN; use None for a run that never succeeded")
    ranked: list[float | None] = [*numbers, *([None] * (len(runs) - len(numbers)))]
    n = len(ranked)
    middle = ranked[(n - 1) // 2], ranked[n // 2]
    if middle[0] is None or middle[1] is None:
        return None
    return (middle[0] + middle[1]) / 2.0


# ---------------------------------------------------------------- effect sizes in words
#: Vargha and Delaney's (2000, p. 106) thresholds of A12 for a small, medium and large
#: effect (and their mirror images ``1 - t`` below 0.5); below the small one, negligible.
A12_SMALL = 0.56
A12_MEDIUM = 0.64
A12_LARGE = 0.71


def a12_magnitude(a12: float) -> str:
    """The word Vargha and Delaney give an A12: ``"negligible"`` (``max(A, 1 - A) <
    0.56``), ``"small"`` (from 0.56), ``"medium"`` (from 0.64) or ``"large"`` (from 0.71)."""
    if not 0.0 <= a12 <= 1.0:
        raise ValueError(f"A12 must be in [0, 1], got {a12}")
    far = max(a12, 1.0 - a12)
    for word, threshold in (("large", A12_LARGE), ("medium", A12_MEDIUM), ("small", A12_SMALL)):
        if far >= threshold - 1e-12:
            return word
    return "negligible"


# ---------------------------------------------------------------- yes/no outcomes
def _count(value: int, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"{name} must be a whole number >= 0, got {value!r}")
    return int(value)


def fisher_exact(successes_a: int, runs_a: int, successes_b: int, runs_b: int) -> tuple[float, float]:
    """Fisher's exact test of "the success rates of ``a`` and ``b`` differ" (two-sided).

    Fisher, "On the interpretation of chi-square from contingency tables", J. R.
    Stat. Soc. 85 (1922) 87-94.  The 2 x 2 table ``[[s_a, f_a], [s_b, f_b]]`` of
    successes and failures; the p-value sums the hypergeometric probabilities of
    every table with the same margins that is at most as probable as the one seen
    (:func:`scipy.stats.fisher_exact`).  Exact for any number of runs, where the
    chi-square test's approximation fails for a study's 15 seeds.

    Returns:
        ``(odds_ratio, p)``: the sample odds ratio ``(s_a f_b) / (f_a s_b)`` (``inf``
        where only the denominator is 0, ``0.0`` where only the numerator is, NaN where
        both are, e.g. 15/15 against 15/15), and the p-value.
    """
    sa, na = _count(successes_a, "successes_a"), _count(runs_a, "runs_a")
    sb, nb = _count(successes_b, "successes_b"), _count(runs_b, "runs_b")
    if na < 1 or nb < 1 or sa > na or sb > nb:
        raise ValueError(f"need 0 <= successes <= runs >= 1, got {sa}/{na} and {sb}/{nb}")
    fa, fb = na - sa, nb - sb
    p = float(_scipy_stats().fisher_exact([[sa, fa], [sb, fb]], alternative="two-sided").pvalue)
    num, den = sa * fb, fa * sb
    ratio = math.nan if num == den == 0 else math.inf if den == 0 else num / den
    return ratio, min(1.0, p)


def fisher_power(rate_a: float, rate_b: float, runs: int, alpha: float = 0.05) -> float:
    """The exact power of :func:`fisher_exact` at level ``alpha`` with ``runs`` runs a
    method, when the true success rates are ``rate_a`` and ``rate_b``.

    The sum, over every outcome ``(k_a, k_b)`` in ``0..runs`` squared, of its binomial
    probability ``Bin(k_a; runs, rate_a) Bin(k_b; runs, rate_b)`` where the test rejects
    (``p <= alpha``).  No approximation and no randomness: 70 % against 30 % with 15
    runs each gives 0.43, with 30 runs 0.84.
    """
    if not (0.0 <= rate_a <= 1.0 and 0.0 <= rate_b <= 1.0):
        raise ValueError("rates must be probabilities in [0, 1]")
    if not 1 <= runs <= 2000:
        raise ValueError(f"runs must be between 1 and 2,000, got {runs}")
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must be strictly between 0 and 1, got {alpha}")
    k = np.arange(runs + 1)
    pa = _scipy_stats().binom.pmf(k, runs, rate_a)
    pb = _scipy_stats().binom.pmf(k, runs, rate_b)
    power = 0.0
    for i in range(runs + 1):
        for j in range(runs + 1):
            if pa[i] * pb[j] > 0.0 and fisher_exact(i, runs, j, runs)[1] <= alpha:
                power += float(pa[i] * pb[j])
    return min(1.0, power)


def _paired(a: Iterable[float], b: Iterable[float]) -> tuple[np.ndarray, np.ndarray]:
    x, y = _sample(a, "a"), _sample(b, "b")
    if x.shape != y.shape:
        raise ValueError(f"paired samples must be as long: {x.size} and {y.size}")
    return x, y


def mcnemar(a: Iterable[bool], b: Iterable[bool]) -> tuple[int, int, float]:
    """McNemar's exact test of "``a`` and ``b`` succeed equally often" on paired yes/no
    outcomes (run ``i`` of ``a`` with run ``i`` of ``b``: the same seed).

    McNemar, "Note on the sampling error of the difference between correlated
    proportions or percentages", Psychometrika 12 (1947) 153-157.  Only the discordant
    pairs count: ``b10`` (``a`` succeeded, ``b`` not) and ``b01``; under the null
    each discordant pair goes either way with probability 1/2, so the p-value is the
    two-sided binomial test of ``b10`` out of ``b10 + b01`` at 1/2 (exact, for the few
    pairs of a study).  No discordant pair: p = 1.

    Returns:
        ``(b10, b01, p)``.
    """
    x, y = _paired([bool(v) for v in a], [bool(v) for v in b])
    b10 = int(np.sum((x == 1) & (y == 0)))
    b01 = int(np.sum((x == 0) & (y == 1)))
    if b10 + b01 == 0:
        return 0, 0, 1.0
    return b10, b01, float(_scipy_stats().binomtest(b10, b10 + b01, 0.5).pvalue)


def wilcoxon_signed_rank(a: Iterable[float], b: Iterable[float]) -> float:
    """The two-sided Wilcoxon signed-rank test's p-value for paired samples (run ``i``
    of ``a`` with run ``i`` of ``b``).

    Wilcoxon, "Individual comparisons by ranking methods", Biometrics Bulletin 1
    (1945) 80-83.  :func:`scipy.stats.wilcoxon` with ``zero_method="wilcox"``: pairs
    with no difference are dropped, the rest ranked by ``|a_i - b_i|`` (ties get their
    mean rank); exact for small samples without ties, else the normal approximation.
    Every pair equal (e.g. both methods succeed in every key of every run): p = 1.
    """
    x, y = _paired(a, b)
    if np.all(x == y):
        return 1.0
    return float(_scipy_stats().wilcoxon(x, y, zero_method="wilcox", alternative="two-sided").pvalue)


# ---------------------------------------------------------------- anytime performance
def _firsts(first_successes: Iterable[int | None], budget: int) -> np.ndarray:
    """First-success counts as floats, never as ``inf``; each in 1..budget."""
    values = [math.inf if v is None else float(v) for v in first_successes]
    if not values:
        raise ValueError("first_successes is empty")
    if any(not (1 <= v <= budget) for v in values if v != math.inf) or budget < 1:
        raise ValueError(f"first-success counts must lie in 1..budget ({budget})")
    return np.asarray(values)


def _ert(firsts: np.ndarray, budget: int) -> float:
    hit = np.isfinite(firsts)
    p = hit.mean()
    if p == 0.0:
        return math.inf
    return float(firsts[hit].mean() + (1.0 - p) / p * budget)


def ert(first_successes: Iterable[int | None], budget: int) -> float:
    """The expected running time: evaluations a restarted method needs for a first success.

    Price and Storn's and Hansen et al.'s (COCO) estimator: with ``p`` the share of runs
    that succeeded within the ``budget``, ``ERT = mean(first success of the successful
    runs) + (1 - p) / p * budget`` (every unsuccessful run spent the whole budget);
    ``inf`` when no run succeeded.  Example: ``[100, 300, None, None]``, budget 1000:
    200 + 0.5 / 0.5 * 1000 = 1200.

    Args:
        first_successes: per run, the evaluation of its first success (1-based), ``None`` for never.
        budget: the evaluations of every run.
    """
    return _ert(_firsts(first_successes, budget), budget)


def ert_interval(first_successes: Iterable[int | None], budget: int, rng: np.random.Generator,
                 resamples: int = 2000, confidence: float = 0.95) -> tuple[float, float]:
    """A percentile bootstrap interval of :func:`ert` (Efron and Tibshirani, "An
    Introduction to the Bootstrap", 1993, ch. 13).

    ``resamples`` times, as many runs as given are drawn with replacement (from
    ``rng``, so the interval is the same for the same generator state) and their ERT
    computed; the interval's ends are the ``(1 - confidence) / 2`` and ``(1 + confidence) / 2``
    quantiles of those values, each one of them (no interpolation, so an end can be
    ``inf``: a resample without a success).
    """
    if not 1 <= resamples <= 1_000_000:
        raise ValueError("resamples must be between 1 and 1,000,000")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be strictly between 0 and 1, got {confidence}")
    firsts = _firsts(first_successes, budget)
    picks = rng.integers(0, firsts.size, size=(resamples, firsts.size))
    values = np.array([_ert(firsts[row], budget) for row in picks])
    low, high = np.quantile(values, [(1.0 - confidence) / 2.0, (1.0 + confidence) / 2.0], method="inverted_cdf")
    return float(low), float(high)


def success_ecdf(first_successes: Iterable[int | None], evaluations: Sequence[int] | np.ndarray) -> np.ndarray:
    """The fixed-target ECDF: at each count of ``evaluations``, the share of runs that
    had succeeded by then (first success at most that count; ``None``: never)."""
    values = np.array([math.inf if v is None else float(v) for v in first_successes])
    if values.size == 0:
        raise ValueError("first_successes is empty")
    grid = np.asarray(evaluations, dtype=np.float64)
    return (values[None, :] <= grid[:, None]).mean(axis=1)  # type: ignore[no-any-return]
