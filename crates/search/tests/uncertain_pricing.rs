//! The uncertain heuristics' fast pricing (SPEC 7.5) against the plain
//! definitions it replaces, on noisy instances (false alarms and missed
//! detections make the masses inexact in floating point, so an order of
//! operations that differed would show): the stack walk of a restricted
//! copy equals the value of the copy built, to the bit; the bounded
//! duplication price is exact or gives up only above its limit; EPC's
//! choice with its gain bounds is the plain argmax of gain per cost; the
//! heuristics' values are the evaluator's objective.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::uncertain::generate::{make_uncertain, UncertainGenerator};
use diagseq_core::Instance;
use diagseq_search::uncertain::epc::UncertainEpc;
use diagseq_search::uncertain::posterior::{Model, Node, State};
use diagseq_search::uncertain::restricted::{duplicate_value, Scratch};
use diagseq_search::{epc_uncertain, ls_uncertain, Operators};

fn noisy(n: usize, k: usize, seed: u64) -> Instance {
    let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
    let g = UncertainGenerator {
        dont_care: 0.2,
        false_alarm: 0.03,
        missed_detection: 0.07,
        misdiagnosis_cost: 60.0,
    };
    make_uncertain(&inst, &g, seed, 1).unwrap()
}

/// Every vertex of `node` with its state.
fn vertices<'t>(md: &Model, node: &'t Node, s: State, out: &mut Vec<(&'t Node, State)>) {
    if let Node::Test(i, p, f) = node {
        vertices(md, p, md.child(&s, *i, false), out);
        vertices(md, f, md.child(&s, *i, true), out);
    }
    out.push((node, s));
}

/// The LS tree of `inst` as a shape, with the model.
fn ls_shape(md: &Model) -> Node {
    let (epc, _) = UncertainEpc::new(md).build(&md.root());
    let mut climb = diagseq_search::uncertain::local::Climb::new(md, Operators::default(), None);
    climb.run(epc).0
}

/// For seeds 1 to 6: the model of the noisy N x K instance and every vertex
/// of its LS tree with its state.
fn for_each_ls_tree(n: usize, k: usize, mut f: impl FnMut(u64, &Model, &[(&Node, State)])) {
    for seed in 1..=6 {
        let inst = noisy(n, k, seed);
        let md = Model::new(&inst).unwrap();
        let tree = ls_shape(&md);
        let mut all = Vec::new();
        vertices(&md, &tree, md.root(), &mut all);
        f(seed, &md, &all);
    }
}

#[test]
fn restricted_walk_equals_the_copy_built() {
    for_each_ls_tree(9, 13, |seed, md, all| {
        let mut checked = 0;
        for (node, s) in all {
            for i in (0..md.n).filter(|&i| md.valid(s, i)) {
                for fails in [false, true] {
                    let c = md.child(s, i, fails);
                    let walk = md.restricted_value(node, &c, (i, fails));
                    let copy = md.restrict(node, &c, (i, fails));
                    let built = md.value(&copy, &c);
                    assert_eq!(walk.to_bits(), built.to_bits(), "seed {seed} task {i}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 50, "seed {seed}: only {checked} restrictions");
    });
}

#[test]
fn bounded_duplication_is_exact_or_above_its_limit() {
    let mut gave_up = 0;
    for_each_ls_tree(9, 13, |_seed, md, all| {
        let mut sc = Scratch::default();
        for (node, s) in all.iter().filter(|(n, _)| matches!(n, Node::Test(..))) {
            for i in (0..md.n).filter(|&i| md.valid(s, i)) {
                let base = Model::mass(s) * md.inst.cost(s.pos, i);
                let exact = base
                    + md.restricted_value(node, &md.child(s, i, false), (i, false))
                    + md.restricted_value(node, &md.child(s, i, true), (i, true));
                let free = duplicate_value(md, &mut sc, node, s, i, base, f64::INFINITY);
                assert_eq!(free.to_bits(), exact.to_bits());
                let roomy = duplicate_value(md, &mut sc, node, s, i, base, exact * 1.001);
                assert_eq!(roomy.to_bits(), exact.to_bits());
                let tight = duplicate_value(md, &mut sc, node, s, i, base, exact * 0.5);
                assert!(tight.is_infinite() || tight.to_bits() == exact.to_bits());
                gave_up += tight.is_infinite() as usize;
            }
        }
    });
    assert!(
        gave_up > 0,
        "a limit of half the value never stopped a walk"
    );
}

/// EPC's choice by its definition: the largest gain per cost (a zero-cost
/// task first, the larger gain first), the lowest task on ties, None by
/// the stopping rule.
fn plain_choice(md: &Model, s: &State) -> Option<usize> {
    if Model::live(s) <= 1 {
        return None;
    }
    let (mut cheapest, mut best) = (f64::INFINITY, None::<(bool, f64, usize)>);
    for i in 0..md.n {
        let Some(gain) = md.information_gain(s, i).filter(|&g| g > 1e-12) else {
            continue;
        };
        let cost = md.inst.cost(s.pos, i);
        cheapest = cheapest.min(cost + md.inst.return_cost(md.inst.after(s.pos, i)));
        let cand = if cost > 0.0 {
            (false, gain / cost, i)
        } else {
            (true, gain, i)
        };
        let better = best.is_none_or(|(z, key, _)| (cand.0 && !z) || (cand.0 == z && cand.1 > key));
        if better {
            best = Some(cand);
        }
    }
    if Model::mass(s) * cheapest >= md.stop(s).0 {
        return None;
    }
    best.map(|b| b.2)
}

#[test]
fn epc_choice_is_the_plain_argmax() {
    let mut states = 0;
    for_each_ls_tree(10, 14, |seed, md, all| {
        let mut epc = UncertainEpc::new(md);
        for (_, s) in all {
            for i in (0..md.n).filter(|&i| md.valid(s, i)) {
                for fails in [false, true] {
                    let c = md.child(s, i, fails);
                    assert_eq!(epc.choose(&c), plain_choice(md, &c), "seed {seed}");
                    states += 1;
                }
            }
        }
    });
    assert!(states > 500, "only {states} states");
}

#[test]
fn heuristic_values_are_the_evaluators_objective() {
    for seed in 1..=4 {
        let inst = noisy(12, 16, seed);
        let u = inst.uncertain().unwrap();
        for out in [
            epc_uncertain(&inst),
            ls_uncertain(&inst, Operators::default(), None),
        ] {
            let tree = out.tree.as_ref().unwrap();
            let ev = diagseq_core::uncertain::evaluate(&inst, u, tree).unwrap();
            let v = out.value.unwrap();
            assert!((v - ev.objective).abs() <= 1e-9 * ev.objective.max(1.0));
        }
    }
}
