//! Multiple faults with OR signatures (SPEC section 7.4): the expansion of
//! an instance with `max_faults: m` into the equivalent single-fault
//! instance over hypotheses.
//!
//! Faults occur independently, fault k with marginal probability p_k
//! (0 < p_k < 1). A hypothesis is a set S of 1..m faults; its prior is
//! proportional to prod_{k in S} p_k prod_{k not in S} (1 - p_k), which,
//! after dividing by the common factor prod_k (1 - p_k), is
//! prod_{k in S} p_k / (1 - p_k): that is what is computed, then normalised
//! over the hypotheses. A task fails under S if it fails under any member
//! (the OR of the members' signatures). Hypotheses are named by joining
//! the members' names with `+` in file order and listed by size, then in
//! lexicographic order of the members' file positions. Identical OR
//! signatures are common (masking), so the expanded instance has
//! `ambiguity_groups: true`; it keeps the original name and extra fields.
//!
//! With m = 1 the hypotheses are the faults themselves with priors
//! proportional to p_k / (1 - p_k) (SPEC 7.6).

use crate::error::ValidationError;
use crate::instance::{Instance, InstanceData, MAX_FAULTS};

/// The number of hypotheses of `k` faults with at most `m` at once,
/// sum_{s=1}^{m} C(k, s), or `u128::MAX` where it does not fit.
pub fn hypothesis_count(k: usize, m: usize) -> u128 {
    let mut total: u128 = 0;
    let mut c: u128 = 1;
    for s in 1..=m.min(k) {
        // C(k, s) = C(k, s-1) * (k - s + 1) / s, exact in integers, the
        // division first (with g = gcd(C(k, s-1), s), s / g divides k - s + 1),
        // so that only a C(k, s) past 128 bits overflows.
        let (a, b) = (s as u128, (k - s + 1) as u128);
        let g = gcd(c, a);
        c = match (c / g).checked_mul(b / (a / g)) {
            Some(x) => x,
            None => return u128::MAX,
        };
        total = match total.checked_add(c) {
            Some(t) => t,
            None => return u128::MAX,
        };
    }
    total
}

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// [`hypothesis_count`] written out: exact where it fits in 128 bits, else
/// about it in scientific notation (the sum of the binomials in log10, so
/// that no count overflows).
pub fn hypothesis_count_text(k: usize, m: usize) -> String {
    let count = hypothesis_count(k, m);
    if count < u128::MAX {
        return count.to_string();
    }
    // log10 of C(k, s) and of the running sum.
    let (mut lc, mut lt) = (0.0f64, f64::NEG_INFINITY);
    for s in 1..=m.min(k) {
        lc += ((k - s + 1) as f64).log10() - (s as f64).log10();
        let (hi, lo) = if lc > lt { (lc, lt) } else { (lt, lc) };
        lt = hi + (1.0 + 10f64.powf(lo - hi)).log10();
    }
    let e = lt.floor();
    format!("about {:.3}e{e}", 10f64.powf(lt - e))
}

/// The generator's multi-fault model: fault k is present independently with
/// marginal probability `rate * prior_k`, where `prior_k` is its
/// single-fault prior in `data` (summing to 1), so `rate` is the expected
/// number of faults present on a board (before conditioning on at least one).
/// The result has `max_faults: m` and those marginals; signatures, durations
/// and names are `data`'s. Marginals are rounded to 9 decimals (at least
/// 1e-9, so none is 0); `rate` must lie in (0, 1] so every marginal is below
/// 1 (priors of 1 aside: K = 1).
pub fn with_marginal_rates(data: &InstanceData, m: usize, rate: f64) -> InstanceData {
    let mut out = data.clone();
    for f in &mut out.faults {
        f.1 = ((f.1 * rate * 1e9).round() / 1e9).clamp(1e-9, 1.0 - 1e-9);
    }
    out.max_faults = Some(m);
    out
}

/// Generated instance `index` of `cfg` read as a multi-fault instance with
/// at most `m` faults and fault rate `rate` ([`with_marginal_rates`]); the
/// fault-free F1 is left out (a hypothesis has 1..m faults), whatever
/// `cfg.fault_free` says. The data still has `max_faults` (not expanded).
pub fn generated(
    cfg: &crate::generator::GeneratorConfig,
    index: usize,
    m: usize,
    rate: f64,
) -> Result<InstanceData, crate::Error> {
    let mut cfg = cfg.clone();
    cfg.fault_free = false;
    let single = crate::generator::generate(&cfg, index)?;
    Ok(with_marginal_rates(&single.to_data(), m, rate))
}

/// Checks the multi-fault fields of `data` (m >= 1, marginal rates in
/// (0, 1), no `+` in names, a supported number of hypotheses).
fn check(data: &InstanceData, m: usize) -> Result<(), ValidationError> {
    if m == 0 {
        return Err(ValidationError::MaxFaultsZero);
    }
    if !data.uncertain.is_empty() || data.faults.iter().any(|f| f.2.contains('x')) {
        // An uncertain field without `misdiagnosis_cost` is an error of its
        // own (SPEC 7.5), whatever `max_faults` says.
        if data.uncertain.misdiagnosis_cost.is_none() {
            return Err(ValidationError::MissingMisdiagnosisCost);
        }
        return Err(ValidationError::UncertainField {
            field: "max_faults".into(),
            message: "multiple faults with uncertain outcomes are not supported yet".into(),
        });
    }
    for (index, (name, p, _)) in data.faults.iter().enumerate() {
        if name.contains('+') {
            return Err(ValidationError::PlusInName {
                index,
                name: name.clone(),
            });
        }
        if !(p.is_finite() && *p > 0.0 && *p < 1.0) {
            return Err(ValidationError::MarginalProbability { index, value: *p });
        }
    }
    let k = data.faults.len();
    let count = hypothesis_count(k, m);
    if count > MAX_FAULTS as u128 {
        return Err(ValidationError::TooManyHypotheses {
            m,
            faults: k,
            count: hypothesis_count_text(k, m),
            max: MAX_FAULTS,
        });
    }
    Ok(())
}

/// The OR of the members' signatures ('1' wherever a member fails).
fn or_signature(data: &InstanceData, members: &[usize]) -> String {
    let n = data.faults.first().map_or(0, |f| f.2.chars().count());
    let mut out = vec!['0'; n];
    for &k in members {
        for (i, c) in data.faults[k].2.chars().enumerate().take(n) {
            if c != '0' {
                // '1' (and any other character, which validation of the
                // expanded instance then names) wins over '0'.
                out[i] = if out[i] == '0' { c } else { out[i] };
            }
        }
    }
    out.into_iter().collect()
}

/// Every set of `size` fault indices of 0..k, in lexicographic order.
fn combinations(k: usize, size: usize, mut visit: impl FnMut(&[usize])) {
    let mut idx: Vec<usize> = (0..size).collect();
    if size > k {
        return;
    }
    loop {
        visit(&idx);
        // The rightmost index that can still move right.
        let Some(i) = (0..size).rev().find(|&i| idx[i] < k - size + i) else {
            return;
        };
        idx[i] += 1;
        for j in i + 1..size {
            idx[j] = idx[j - 1] + 1;
        }
    }
}

/// The single-fault instance over the hypotheses of `data` (which has
/// `max_faults`); its data, to be validated by [`crate::Instance::new`].
pub fn expand(data: &InstanceData) -> Result<InstanceData, ValidationError> {
    let m = data.max_faults.unwrap_or(1);
    check(data, m)?;
    let k = data.faults.len();
    let odds: Vec<f64> = data.faults.iter().map(|f| f.1 / (1.0 - f.1)).collect();
    let mut hyps: Vec<(String, f64, String)> = Vec::new();
    for size in 1..=m.min(k) {
        combinations(k, size, |members| {
            let name = members
                .iter()
                .map(|&j| data.faults[j].0.as_str())
                .collect::<Vec<_>>()
                .join("+");
            let weight = members.iter().map(|&j| odds[j]).product::<f64>();
            hyps.push((name, weight, or_signature(data, members)));
        });
    }
    let total: f64 = hyps.iter().map(|h| h.1).sum();
    for h in &mut hyps {
        h.1 /= total;
    }
    let mut extra = data.extra.clone();
    extra.remove("max_faults");
    extra.remove("ambiguity_groups");
    Ok(InstanceData {
        name: data.name.clone(),
        tasks: data.tasks.clone(),
        faults: hyps,
        durations: data.durations.clone(),
        ambiguity_groups: true,
        max_faults: None,
        uncertain: Default::default(),
        poses: data.poses.clone(),
        stationary: data.stationary.clone(),
        classes: data.classes.clone(),
        extra,
    })
}

/// The hypothesis that `name` means when it lists known faults in another
/// order than the file's (`"F5+F1"` for `"F1+F5"`): the members are
/// faults of the instance (the hypotheses of one fault, which come first
/// in file order), each once, and their file-order name is a hypothesis of
/// it. `None` otherwise, and for a name that is already a fault. Names in
/// another order stay refused (SPEC 7.4); this only helps the message.
pub fn file_order_name(instance: &Instance, name: &str) -> Option<String> {
    if instance.fault_index(name).is_some() || !name.contains('+') {
        return None;
    }
    let mut members = name
        .split('+')
        .map(|part| instance.fault_index(part).filter(|_| !part.contains('+')))
        .collect::<Option<Vec<usize>>>()?;
    members.sort_unstable();
    if members.windows(2).any(|w| w[0] == w[1]) {
        return None;
    }
    let ordered = members
        .iter()
        .map(|&k| instance.faults()[k].name.as_str())
        .collect::<Vec<_>>()
        .join("+");
    instance.fault_index(&ordered).map(|_| ordered)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Three faults over two probes, at most `m` at once.
    pub(crate) fn data(m: usize) -> InstanceData {
        InstanceData {
            name: "mf".into(),
            tasks: vec!["A".into(), "B".into()],
            faults: vec![
                ("F1".into(), 0.1, "10".into()),
                ("F2".into(), 0.2, "01".into()),
                ("F3".into(), 0.5, "11".into()),
            ],
            durations: vec![vec![0.0, 1.0, 1.0]; 3],
            ambiguity_groups: false,
            max_faults: Some(m),
            ..InstanceData::default()
        }
    }

    #[test]
    fn hypotheses_are_named_ordered_and_priced_as_the_spec_says() {
        let e = expand(&data(2)).unwrap();
        let names: Vec<&str> = e.faults.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(names, ["F1", "F2", "F3", "F1+F2", "F1+F3", "F2+F3"]);
        let sigs: Vec<&str> = e.faults.iter().map(|f| f.2.as_str()).collect();
        assert_eq!(sigs, ["10", "01", "11", "11", "11", "11"]);
        // Hand-computed: weights prod p/(1-p) over members, normalised.
        let (o1, o2, o3) = (0.1 / 0.9, 0.2 / 0.8, 0.5 / 0.5);
        let w = [o1, o2, o3, o1 * o2, o1 * o3, o2 * o3];
        let total: f64 = w.iter().sum();
        for (h, wi) in e.faults.iter().zip(w) {
            assert!(
                (h.1 - wi / total).abs() < 1e-15,
                "{}: {} vs {}",
                h.0,
                h.1,
                wi / total
            );
        }
        // The same from the SPEC's formula with every factor written out.
        let p = [0.1, 0.2, 0.5];
        let full = |s: &[usize]| -> f64 {
            (0..3)
                .map(|k| if s.contains(&k) { p[k] } else { 1.0 - p[k] })
                .product()
        };
        let sets: [&[usize]; 6] = [&[0], &[1], &[2], &[0, 1], &[0, 2], &[1, 2]];
        let z: f64 = sets.iter().map(|s| full(s)).sum();
        for (h, s) in e.faults.iter().zip(sets) {
            assert!((h.1 - full(s) / z).abs() < 1e-12);
        }
        assert!(e.ambiguity_groups);
    }

    #[test]
    fn one_fault_at_a_time_gives_priors_proportional_to_the_odds() {
        let e = expand(&data(1)).unwrap();
        let odds = [0.1 / 0.9, 0.2 / 0.8, 1.0];
        let total: f64 = odds.iter().sum();
        for (h, o) in e.faults.iter().zip(odds) {
            assert!((h.1 - o / total).abs() < 1e-15);
        }
        // m > K means m = K: the full set F1+F2+F3 is the last hypothesis.
        let all = expand(&data(9)).unwrap();
        assert_eq!(all.faults.len(), 7);
        assert_eq!(all.faults[6].0, "F1+F2+F3");
    }

    #[test]
    fn bad_multi_fault_data_is_refused_naming_the_field() {
        let mut d = data(2);
        d.faults[1].1 = 1.0;
        let e = expand(&d).unwrap_err().to_string();
        assert!(e.contains("faults[1].probability = 1"), "{e}");
        let mut d = data(2);
        d.faults[0].0 = "F1+x".into();
        assert!(expand(&d).unwrap_err().to_string().contains("'+'"));
        assert_eq!(
            expand(&data(0)).unwrap_err(),
            ValidationError::MaxFaultsZero
        );
        assert_eq!(hypothesis_count(40, 2), 820);
        assert_eq!(hypothesis_count(60, 2), 1830);
        assert_eq!(hypothesis_count_text(60, 2), "1830");
        // Past 2^128: 2^200 - 1 hypotheses, not the saturated u128.
        assert_eq!(hypothesis_count_text(200, 200), "about 1.607e60");
        // C(200, 32) * 32 overflows 128 bits while the sum fits: exact.
        assert_eq!(
            hypothesis_count_text(200, 32),
            "14607709904230462526429466687654500753"
        );
        // Past f64's range as a number, not in log10.
        assert_eq!(hypothesis_count_text(2000, 2000), "about 1.148e602");
        // 100 faults, at most 3 at once: 100 + 4950 + 161700 hypotheses.
        let mut big = data(3);
        big.faults = (0..100)
            .map(|i| (format!("F{i}"), 0.1, "10".into()))
            .collect();
        let e = expand(&big).unwrap_err().to_string();
        assert!(e.contains("166750 hypotheses"), "{e}");
    }
}
