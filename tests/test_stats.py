"""Statistics for comparing methods (issue 12, "The study"; issue 11, item 6).

Each test pins a value that a plausible wrong implementation gets wrong: the normal
(Wald) interval instead of Wilson's, ties counted as 0 or 1 in A12, Holm's
multipliers off by one or not made monotone, a one-sided p-value, "never" dropped
from a median.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import stats as scipy_stats

from cga.methods.ga import CyclicGA, GAConfig, Scores
from cga.stats import (
    SuccessRate,
    a12_magnitude,
    ert,
    ert_interval,
    first_success,
    fisher_exact,
    fisher_power,
    holm,
    mann_whitney,
    mcnemar,
    success_ecdf,
    wilcoxon_signed_rank,
    median_first_success,
    median_iqr,
    vargha_delaney_a12,
    wilson_interval,
)

Z95 = 1.959963984540054  # the standard normal's 0.975 quantile


# ---------------------------------------------------------------- Wilson
def test_wilson_hand_worked_values() -> None:
    # k = 0: (0, z^2 / (n + z^2));  k = n: (n / (n + z^2), 1)
    z2 = Z95 * Z95
    assert wilson_interval(0, 15) == (0.0, pytest.approx(z2 / (15 + z2), abs=1e-12))
    assert wilson_interval(0, 15)[1] == pytest.approx(0.20388, abs=1e-5)
    assert wilson_interval(15, 15) == (pytest.approx(15 / (15 + z2), abs=1e-12), 1.0)
    assert wilson_interval(15, 15)[0] == pytest.approx(0.79612, abs=1e-5)
    # 7/15 worked from the formula: centre (7/15 + z^2/30) / (1 + z^2/15) = 0.47346,
    # half 1.95996 / 1.25610 * sqrt(0.016593 + 0.0042683) = 0.22537
    low, high = wilson_interval(7, 15)
    assert low == pytest.approx(0.24810, abs=1e-5)
    assert high == pytest.approx(0.69883, abs=1e-5)
    # the normal (Wald) interval would be 0.4667 -+ 0.2525 = (0.2142, 0.7191)
    assert abs(low - 0.2142) > 0.03 and abs(high - 0.7191) > 0.02


@pytest.mark.parametrize("confidence", [0.8, 0.9, 0.95, 0.99])
@pytest.mark.parametrize("trials", [1, 2, 5, 15, 30, 100])
def test_wilson_agrees_with_scipy_binomtest(trials: int, confidence: float) -> None:
    for successes in range(trials + 1):
        ci = scipy_stats.binomtest(successes, trials).proportion_ci(confidence_level=confidence, method="wilson")
        low, high = wilson_interval(successes, trials, confidence)
        assert low == pytest.approx(ci.low, abs=1e-12)
        assert high == pytest.approx(ci.high, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 500).flatmap(lambda n: st.tuples(st.integers(0, n), st.just(n))),
       st.floats(0.5, 0.999))
def test_wilson_holds_the_rate_and_narrows_with_less_confidence(case: tuple[int, int], confidence: float) -> None:
    successes, trials = case
    low, high = wilson_interval(successes, trials, confidence)
    assert 0.0 <= low <= successes / trials <= high <= 1.0
    wider = wilson_interval(successes, trials, min(0.9999, confidence + 0.0005))
    assert wider[0] <= low and high <= wider[1]


@pytest.mark.parametrize(
    "successes, trials, confidence",
    [(0, 0, 0.95), (1, 0, 0.95), (-1, 15, 0.95), (16, 15, 0.95), (3, 15, 0.0), (3, 15, 1.0),
     (3, 15, 1.5), (3, 15, -0.1), (2.5, 15, 0.95), (True, 15, 0.95)],
)
def test_wilson_rejects_what_is_no_binomial_count(successes: int, trials: int, confidence: float) -> None:
    with pytest.raises(ValueError):
        wilson_interval(successes, trials, confidence)


def test_success_rate_record_and_text() -> None:
    rate = SuccessRate.of(7, 15)
    assert (rate.successes, rate.trials, rate.rate) == (7, 15, 7 / 15)
    assert (rate.low, rate.high) == wilson_interval(7, 15)
    assert rate.text() == "7/15 (47 %, 95 % CI 25-70 %)"
    assert SuccessRate.of(0, 15).text() == "0/15 (0 %, 95 % CI 0-20 %)"
    assert rate.cell() == "7/15 (25-70 %)" and "," not in SuccessRate.of(1, 3).cell()
    assert SuccessRate.of(15, 15).text() == "15/15 (100 %, 95 % CI 80-100 %)"
    # z = 2.5758: centre 0.47689, half 0.27646; z = 3.2905: centre 0.48064, half 0.32332
    assert SuccessRate.of(7, 15, 0.99).text() == "7/15 (47 %, 99 % CI 20-75 %)"
    assert SuccessRate.of(7, 15, 0.999).text() == "7/15 (47 %, 99.9 % CI 16-80 %)"
    assert SuccessRate.of_flags([True, False, True, True]) == SuccessRate.of(3, 4)
    with pytest.raises(AttributeError):
        rate.successes = 8  # type: ignore[misc]


def test_success_rate_refuses_figures_that_do_not_belong_together() -> None:
    with pytest.raises(ValueError):
        SuccessRate(7, 15, 0.5, *wilson_interval(7, 15))
    with pytest.raises(ValueError):
        SuccessRate(7, 15, 7 / 15, 0.2142, 0.7191)  # the Wald interval
    with pytest.raises(ValueError):
        SuccessRate.of(16, 15)


# ---------------------------------------------------------------- median and quartiles
def test_median_iqr_hand_worked() -> None:
    # linear interpolation (type 7): position 1 + (n - 1) q; Tukey's hinges would give 1.5 and 3.5
    assert median_iqr([4, 1, 3, 2]) == (2.5, 1.75, 3.25)
    assert median_iqr([1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 100]) == (6.0, 3.5, 8.5)
    assert median_iqr([180000.0]) == (180000.0, 180000.0, 180000.0)
    assert median_iqr(np.array([3.0, 1.0, 2.0])) == (2.0, 1.5, 2.5)


@pytest.mark.parametrize("bad", [[], [1.0, math.nan], [[1.0, 2.0]]])
def test_median_iqr_rejects_empty_nan_and_nested(bad: list) -> None:
    with pytest.raises(ValueError):
        median_iqr(bad)


# ---------------------------------------------------------------- A12
def test_a12_hand_worked_with_ties_counting_half() -> None:
    # pairs (1,2) lose, (2,2) tie, (3,2) win: (0 + 0.5 + 1) / 3; ties as 0 give 1/3, as 1 give 2/3
    assert vargha_delaney_a12([1, 2, 3], [2]) == 0.5
    # (3,1) win, (3,3) tie, twice: (1 + 0.5 + 1 + 0.5) / 4
    assert vargha_delaney_a12([3, 3], [1, 3]) == 0.75
    assert vargha_delaney_a12([3, 3], [1, 3]) + vargha_delaney_a12([1, 3], [3, 3]) == 1.0
    assert vargha_delaney_a12([5, 6, 7], [1, 2]) == 1.0
    assert vargha_delaney_a12([1, 2], [5, 6, 7]) == 0.0
    assert vargha_delaney_a12([180000.0] * 15, [180000.0] * 15) == 0.5


def test_a12_is_mann_whitney_u_over_the_pairs() -> None:
    rng = np.random.default_rng(np.random.SeedSequence(2012))
    for _ in range(50):
        a = rng.integers(0, 8, size=int(rng.integers(1, 20)))  # small integers: many ties
        b = rng.integers(0, 8, size=int(rng.integers(1, 20)))
        u_a = scipy_stats.mannwhitneyu(a, b, alternative="two-sided").statistic
        assert vargha_delaney_a12(a, b) == pytest.approx(u_a / (a.size * b.size), abs=1e-12)
        assert vargha_delaney_a12(a, b) + vargha_delaney_a12(b, a) == pytest.approx(1.0, abs=1e-12)


# ---------------------------------------------------------------- Mann-Whitney
def test_mann_whitney_is_two_sided() -> None:
    # [1, 2, 3] all below [4, 5, 6]: the exact null has C(6, 3) = 20 equally likely rank sets,
    # one as extreme on each side: two-sided p = 2 / 20 (one-sided would be 0.05)
    assert mann_whitney([1, 2, 3], [4, 5, 6]) == pytest.approx(0.1, abs=1e-12)
    assert mann_whitney([4, 5, 6], [1, 2, 3]) == pytest.approx(0.1, abs=1e-12)
    assert mann_whitney(range(15), range(100, 115)) < 1e-5


def test_mann_whitney_agrees_with_scipy_with_ties() -> None:
    a = [179999.4, 180000.0, 180000.0, 178648.0, 180000.0]
    b = [175000.0, 180000.0, 177000.0, 176500.0, 179547.0, 178000.0]
    assert mann_whitney(a, b) == pytest.approx(scipy_stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)


def test_mann_whitney_of_identical_constant_samples_is_one() -> None:
    # every run of both methods at the maximal fitness: the variance is 0; no evidence, not NaN
    assert mann_whitney([180000.0] * 15, [180000.0] * 15) == 1.0
    assert mann_whitney([3], [3]) == 1.0
    # constant within each sample but different between them is evidence, not a tie
    assert mann_whitney([1.0] * 10, [2.0] * 10) < 1e-3


@pytest.mark.parametrize("a, b", [([], [1.0]), ([1.0], []), ([math.nan, 1.0], [1.0, 2.0])])
def test_mann_whitney_rejects_empty_and_nan(a: list, b: list) -> None:
    with pytest.raises(ValueError):
        mann_whitney(a, b)


# ---------------------------------------------------------------- Holm
def test_holm_hand_worked() -> None:
    # sorted 0.01, 0.03, 0.04 times 3, 2, 1 = 0.03, 0.06, 0.04 -> monotone 0.03, 0.06, 0.06
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06], abs=1e-15)
    # sorted 0.001, 0.03, 0.04, 0.2 times 4, 3, 2, 1 = 0.004, 0.09, 0.08 -> 0.09, 0.2
    assert holm([0.04, 0.001, 0.03, 0.2]) == pytest.approx([0.09, 0.004, 0.09, 0.2], abs=1e-15)
    # capped at 1, and the cap carries down the order
    assert holm([0.5, 0.6]) == [1.0, 1.0]
    assert holm([0.3, 0.01, 0.9]) == pytest.approx([0.6, 0.03, 0.9], abs=1e-15)
    assert holm([0.02]) == [0.02]
    assert holm([]) == []
    assert holm([0.01, 0.01]) == [0.02, 0.02]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=12))
def test_holm_bounds(pvalues: list[float]) -> None:
    adjusted = holm(pvalues)
    m = len(pvalues)
    for raw, adj in zip(pvalues, adjusted):
        assert raw <= adj <= min(1.0, m * raw) + 1e-15  # never below raw, never above Bonferroni
    # monotone in the order of the raw values
    order = sorted(range(m), key=lambda i: pvalues[i])
    assert all(adjusted[i] <= adjusted[j] for i, j in zip(order, order[1:]))


@pytest.mark.parametrize("bad", [[0.5, 1.5], [-0.01], [math.nan]])
def test_holm_rejects_what_is_no_p_value(bad: list[float]) -> None:
    with pytest.raises(ValueError):
        holm(bad)


# ---------------------------------------------------------------- first success
def test_first_success_reads_the_log_columns() -> None:
    # log.csv: best_reached and evaluations, one row per generation of 64
    evaluations = [64, 128, 192, 256, 320]
    assert first_success([False, False, True, False, True], evaluations) == 192
    assert first_success([True, False, False, False, False], evaluations) == 64
    assert first_success([False] * 5, evaluations) is None
    assert first_success(np.array([0, 0, 0, 0, 1], dtype=bool), np.array(evaluations)) == 320
    # one evaluation per row: row i is i + 1 evaluations
    assert first_success([False, True, True]) == 2
    assert first_success([]) is None


def test_first_success_of_a_ga_run_log() -> None:
    # the columns as the GA writes them to log.csv; the evaluator reports the light reached
    # from its fourth call (generation 3) on, so the run first succeeded after 4 x 8 evaluations
    calls = []

    def evaluate(population: np.ndarray, keys: np.ndarray) -> Scores:
        calls.append(len(population))
        n = len(population)
        reached = np.full(n, 1000.0 if len(calls) >= 4 else np.nan)
        return Scores(np.arange(n, dtype=float), np.zeros(n), reached, np.zeros(n), np.zeros(n))

    ga = CyclicGA(GAConfig(population=8, generations=6), evaluate, np.random.SeedSequence(12))
    rows = [record.row() for record in ga.run()]
    assert first_success([bool(r["best_reached"]) for r in rows], [int(r["evaluations"]) for r in rows]) == 32


@pytest.mark.parametrize(
    "reached, evaluations",
    [([True, False], [64]), ([True, False], [64, 64]), ([False, True], [128, 64]),
     ([True], [0]), ([True], [1.5])],
)
def test_first_success_rejects_a_bad_evaluation_column(reached: list[bool], evaluations: list) -> None:
    with pytest.raises(ValueError):
        first_success(reached, evaluations)


def test_median_first_success_ranks_never_above_every_number() -> None:
    assert median_first_success([100, None, 300]) == 300.0  # dropping never would give 200
    assert median_first_success([None, 100, None]) is None
    assert median_first_success([300, 100, 200, None]) == 250.0
    assert median_first_success([100, 200, None, None]) is None
    assert median_first_success([200, 100]) == 150.0
    assert median_first_success([None]) is None
    assert median_first_success([64 * 12] * 8 + [None] * 7) == 768.0
    assert median_first_success([64 * 12] * 7 + [None] * 8) is None
    with pytest.raises(ValueError):
        median_first_success([])


def test_the_95_percent_z_is_scipys_to_the_bit() -> None:
    from cga.stats import Z_95

    assert Z_95 == float(scipy_stats.norm.ppf(1.0 - (1.0 - 0.95) / 2.0))
    # other confidences still ask scipy: a 90 % interval is narrower
    low, high = wilson_interval(7, 20)
    low90, high90 = wilson_interval(7, 20, 0.9)
    assert low < low90 < high90 < high
# ---------------------------------------------------------------- A12 in words
@pytest.mark.parametrize("a12, word", [(0.5, "negligible"), (0.559, "negligible"), (0.441, "negligible"),
                                       (0.56, "small"), (0.44, "small"), (0.639, "small"), (0.64, "medium"),
                                       (0.36, "medium"), (0.709, "medium"), (0.71, "large"), (0.29, "large"),
                                       (1.0, "large"), (0.0, "large")])
def test_a12_words_are_vargha_and_delaneys_thresholds_mirrored(a12: float, word: str) -> None:
    assert a12_magnitude(a12) == word


# ---------------------------------------------------------------- Fisher
def _hypergeometric_p(a: int, b: int, c: int, d: int) -> float:
    """Fisher's two-sided p by hand: every table with the margins of [[a, b], [c, d]]
    at most as probable as it (a relative tolerance for equal probabilities)."""
    row, col, n = a + b, a + c, a + b + c + d

    def prob(x: int) -> float:
        return math.comb(col, x) * math.comb(n - col, row - x) / math.comb(n, row)

    seen = prob(a)
    return sum(prob(x) for x in range(max(0, row + col - n), min(row, col) + 1) if prob(x) <= seen * (1 + 1e-7))


def test_fisher_hand_worked_and_by_enumeration() -> None:
    # 14/20 against 6/20, the flags: odds ratio (14 * 14) / (6 * 6) = 5.444
    ratio, p = fisher_exact(14, 20, 6, 20)
    assert ratio == pytest.approx(196 / 36)
    assert p == pytest.approx(_hypergeometric_p(14, 6, 6, 14), rel=1e-9)
    assert p == pytest.approx(0.02564, abs=1e-5)
    for case in [(3, 5, 0, 5), (0, 15, 0, 15), (15, 15, 10, 15), (1, 2, 2, 3), (7, 15, 8, 15)]:
        assert fisher_exact(*case)[1] == pytest.approx(
            _hypergeometric_p(case[0], case[1] - case[0], case[2], case[3] - case[2]), rel=1e-9)


def test_fisher_odds_ratio_at_the_edges() -> None:
    assert fisher_exact(5, 5, 2, 5)[0] == math.inf          # no failure of a: denominator 0
    assert fisher_exact(0, 5, 2, 5)[0] == 0.0
    ratio, p = fisher_exact(15, 15, 15, 15)
    assert math.isnan(ratio) and p == 1.0
    with pytest.raises(ValueError):
        fisher_exact(6, 5, 1, 5)
    with pytest.raises(ValueError):
        fisher_exact(1, 0, 1, 5)


def test_fisher_power_exact_against_a_seeded_simulation() -> None:
    # 70 % against 30 %: the "about 30 runs for power 0.84"
    assert fisher_power(0.7, 0.3, 30) == pytest.approx(0.84, abs=0.005)
    power = fisher_power(0.7, 0.3, 15)
    rng = np.random.default_rng(np.random.SeedSequence(24))
    a, b = rng.binomial(15, 0.7, 4000), rng.binomial(15, 0.3, 4000)
    simulated = np.mean([scipy_stats.fisher_exact([[x, 15 - x], [y, 15 - y]]).pvalue <= 0.05 for x, y in zip(a, b)])
    assert power == pytest.approx(simulated, abs=0.025)
    assert fisher_power(0.5, 0.5, 15) <= 0.05                       # at the null: at most the level
    assert fisher_power(0.7, 0.3, 15) < fisher_power(0.7, 0.3, 30) < fisher_power(0.9, 0.1, 30)


# ---------------------------------------------------------------- paired tests
def test_mcnemar_counts_discordant_pairs_and_is_an_exact_binomial() -> None:
    a = [True, True, True, True, True, True, False, True, False, True]
    b = [False, False, False, False, False, True, True, True, False, False]
    b10, b01, p = mcnemar(a, b)
    assert (b10, b01) == (6, 1)
    # two-sided exact: 2 * P(X <= 1), X ~ Bin(7, 1/2) = 2 * 8 / 128
    assert p == pytest.approx(16 / 128)
    assert mcnemar([True, False], [True, False]) == (0, 0, 1.0)
    with pytest.raises(ValueError):
        mcnemar([True], [True, False])


def test_wilcoxon_signed_rank_hand_worked_and_pairs_by_position() -> None:
    # differences 1, 2, 2.5, 3, -0.5: ranks of |d| 2, 3, 4, 5, 1; W- = 1, exact two-sided
    # p = 2 * P(W <= 1) = 2 * 2 / 32 (the sums 0 and 1 of ranks 1..5)
    a = [1.0, 2.0, 3.5, 4.0, 0.5]
    b = [0.0, 0.0, 1.0, 1.0, 1.0]
    assert wilcoxon_signed_rank(a, b) == pytest.approx(4 / 32)
    # the same values of b paired otherwise: every difference positive, 2 * 1 / 32 (paired, not pooled)
    assert wilcoxon_signed_rank(a, [0.0, 1.0, 1.0, 1.0, 0.0]) == pytest.approx(2 / 32)
    assert wilcoxon_signed_rank([0.2, 0.4], [0.2, 0.4]) == 1.0


# ---------------------------------------------------------------- ERT and the ECDF
def test_ert_hand_worked() -> None:
    assert ert([100, 300, None, None], 1000) == pytest.approx(200 + 1000)
    assert ert([50, 70], 1000) == pytest.approx(60)
    assert ert([None, None], 1000) == math.inf
    assert ert([10, None, None, None], 100) == pytest.approx(10 + 3 * 100)
    with pytest.raises(ValueError):
        ert([1001], 1000)


def test_ert_bootstrap_is_seeded_and_brackets_the_estimate() -> None:
    firsts = [120, 400, None, 900, 60, None, 300, 2000]
    one = ert_interval(firsts, 5000, np.random.default_rng(7), resamples=500)
    assert one == ert_interval(firsts, 5000, np.random.default_rng(7), resamples=500)
    assert one[0] <= ert(firsts, 5000) <= one[1]
    # by hand: the same resamples, their ERTs, the order statistics at 2.5 % and 97.5 %
    picks = np.random.default_rng(7).integers(0, len(firsts), size=(500, len(firsts)))
    values = sorted(ert([firsts[i] for i in row], 5000) for row in picks)
    assert one == (values[math.ceil(0.025 * 500) - 1], values[math.ceil(0.975 * 500) - 1])
    assert ert_interval([None, 10], 100, np.random.default_rng(1), resamples=400)[1] == math.inf


def test_success_ecdf_counts_never_as_not_yet() -> None:
    assert success_ecdf([5, None, 20, 5], [1, 5, 19, 20, 10**6]).tolist() == [0.0, 0.5, 0.5, 0.75, 0.75]
