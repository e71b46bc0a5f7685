//! The MILP against brute force, limits and MIP starts.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::oracle::brute_force;
use diagseq_core::{evaluate, CheckError, Control, Status};
use diagseq_milp::{solve, MilpConfig, MilpError, Model};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A configuration whose deadline lies `limit` from now.
fn limited(limit: Duration) -> MilpConfig {
    MilpConfig {
        control: Control {
            deadline: Control::deadline_after(Instant::now(), Some(limit)),
            ..Default::default()
        },
        ..Default::default()
    }
}

#[test]
fn both_models_reach_the_brute_force_optimum_on_small_instances() {
    for (n, k, seed) in [
        (3, 4, 1),
        (4, 4, 2),
        (4, 5, 3),
        (5, 5, 4),
        (5, 3, 5),
        (3, 2, 6),
    ] {
        let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
        let (bf, _) = brute_force(&inst).unwrap();
        for model in [Model::Scenario, Model::StateGraph] {
            let out = solve(
                &inst,
                &MilpConfig {
                    model,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(out.status, Status::Optimal, "{model:?} {n}x{k}");
            // The model's objective against the evaluator's value.
            let mut checked = out.clone();
            checked.verify(&inst, 1e-6).unwrap();
            let tree = out.tree.as_ref().unwrap();
            let e = evaluate(&inst, tree).unwrap();
            assert!(
                (e.expected_duration - bf).abs() <= 1e-6 * bf,
                "{model:?} {n}x{k}: {} vs {bf}",
                e.expected_duration
            );
            assert!(out.lower_bound.unwrap() <= e.expected_duration + 1e-9);
        }
    }
}

#[test]
fn a_time_limited_10x10_run_returns_a_tree_and_a_bound_within_the_limit() {
    let _one = watched();
    let inst = generate(&GeneratorConfig::new(10, 10, 1), 2).unwrap();
    let start_tree = diagseq_search::ls(&inst, Default::default()).tree.unwrap();
    let limit = Duration::from_secs(2);
    let t = Instant::now();
    let out = solve(
        &inst,
        &MilpConfig {
            warm_start: Some(start_tree),
            // HiGHS itself must honour the limit (not be left behind).
            stop_grace: Duration::from_secs(30),
            ..limited(limit)
        },
    )
    .unwrap();
    // Stated slack: 2 % + 0.5 s, building included.
    assert!(
        t.elapsed() < limit.mul_f64(1.02) + Duration::from_millis(500),
        "{:?}",
        t.elapsed()
    );
    assert_eq!(out.status, Status::TimeLimit);
    assert_eq!(out.stats["highs_left_behind"], 0.0, "{:?}", out.stats);
    let e = evaluate(&inst, out.tree.as_ref().unwrap()).unwrap();
    assert!(out.lower_bound.unwrap() <= e.expected_duration);
}

#[test]
fn a_mip_start_is_used_the_incumbent_is_no_worse_than_the_start() {
    let _one = watched();
    let inst = generate(&GeneratorConfig::new(10, 10, 1), 3).unwrap();
    let epc = diagseq_search::epc(&inst);
    let out = solve(
        &inst,
        &MilpConfig {
            warm_start: epc.tree.clone(),
            ..limited(Duration::from_millis(300))
        },
    )
    .unwrap();
    assert_eq!(out.stats["mip_start"], 1.0);
    assert!(
        out.value.unwrap() <= epc.value.unwrap() + 1e-9,
        "{:?} vs {:?}",
        out.value,
        epc.value
    );
}

#[test]
fn the_state_graph_cap_is_a_clear_error() {
    let inst = generate(&GeneratorConfig::new(10, 10, 1), 1).unwrap();
    let e = solve(
        &inst,
        &MilpConfig {
            model: Model::StateGraph,
            state_cap: 10,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("more than 10 states"), "{e}");
}

#[test]
fn verify_rejects_a_tree_that_is_not_the_one_the_model_priced() {
    let inst = generate(&GeneratorConfig::new(6, 8, 4), 1).unwrap();
    let mut out = solve(&inst, &MilpConfig::default()).unwrap();
    let epc = diagseq_search::epc(&inst);
    if epc.value.unwrap() <= out.value.unwrap() * (1.0 + 1e-5) {
        panic!("the fixture needs an EPC tree dearer than the optimum");
    }
    out.tree = epc.tree;
    assert!(matches!(
        out.verify(&inst, 1e-6),
        Err(CheckError::ValueMismatch { .. })
    ));
}

#[test]
fn a_model_above_the_memory_limit_is_refused_before_it_is_built() {
    let inst = generate(&GeneratorConfig::new(30, 60, 1), 1).unwrap();
    let t = Instant::now();
    let e = solve(
        &inst,
        &MilpConfig {
            memory_limit_bytes: Some(100 << 20),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, MilpError::MemoryLimit { .. }), "{e}");
    assert!(
        e.to_string().contains("above the memory limit of 100 MB"),
        "{e}"
    );
    assert!(t.elapsed() < Duration::from_secs(1), "{:?}", t.elapsed());
}

/// The CPU time (user + system) that thread `tid` of this process has used,
/// from Linux's /proc (in clock ticks of 1/100 s, the fixed USER_HZ).
fn thread_cpu(tid: &str) -> Duration {
    let stat = std::fs::read_to_string(format!("/proc/self/task/{tid}/stat"))
        .expect("the test reads thread CPU times from Linux's /proc");
    stat_cpu(&stat)
}

/// The CPU time in a /proc stat line.
fn stat_cpu(stat: &str) -> Duration {
    // Fields after the command name (which may hold spaces) in parentheses:
    // the 12th and 13th are utime and stime.
    let rest = &stat[stat.rfind(')').expect("a stat line") + 2..];
    let ticks: u64 = rest
        .split(' ')
        .skip(11)
        .take(2)
        .map(|f| f.parse::<u64>().expect("a tick count"))
        .sum();
    Duration::from_millis(ticks * 10)
}

/// The CPU time of the thread that runs HiGHS under an interrupt flag or a
/// deadline (the solve's thread named "highs"), if one is running. Only the
/// tests that hold [`watched`] start such a thread, and each waits until no
/// HiGHS run is left behind, so there is at most one.
fn highs_cpu() -> Option<Duration> {
    let tasks = std::fs::read_dir("/proc/self/task").expect("Linux's /proc/self/task");
    tasks.flatten().find_map(|t| {
        let comm = std::fs::read_to_string(t.path().join("comm")).ok()?;
        if comm.trim_end() != "highs" {
            return None;
        }
        // The thread may end between the two reads.
        let stat = std::fs::read_to_string(t.path().join("stat")).ok()?;
        Some(stat_cpu(&stat))
    })
}

/// Held by the tests that solve with an interrupt flag or a deadline (see
/// [`highs_cpu`]).
static WATCHED: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Takes [`WATCHED`] once no thread of HiGHS's from an earlier test (one
/// left behind, or one that has sent its answer and is ending) is left (at
/// most 60 s).
fn watched() -> std::sync::MutexGuard<'static, ()> {
    let guard = WATCHED.lock().unwrap_or_else(|e| e.into_inner());
    let t = Instant::now();
    while highs_cpu().is_some() && t.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(highs_cpu().is_none(), "a HiGHS thread still runs");
    guard
}

/// Solves 20x30 (seed 5) with an interrupt flag that is set after 2 s of
/// HiGHS's thread's CPU, when HiGHS is in its presolve (over 10 s of CPU
/// here); returns the outcome, HiGHS's CPU when the flag was set and the
/// wall seconds from the flag to the answer, and the EPC value (the warm
/// start). Timed in CPU, so that a loaded machine (other tests, other
/// builds) does not move the trigger.
fn interrupted_in_presolve(grace: Duration) -> (diagseq_core::Outcome, Duration, f64, f64) {
    let inst = generate(&GeneratorConfig::new(20, 30, 1), 5).unwrap();
    let epc = diagseq_search::epc(&inst);
    let flag = Arc::new(AtomicBool::new(false));
    let setter = flag.clone();
    let returned = Arc::new(AtomicBool::new(false));
    let watcher_returned = returned.clone();
    let when = std::thread::spawn(move || {
        let t = Instant::now();
        while !watcher_returned.load(std::sync::atomic::Ordering::Relaxed) {
            if let Some(used) = highs_cpu().filter(|u| *u >= Duration::from_secs(2)) {
                setter.store(true, std::sync::atomic::Ordering::Relaxed);
                return Some((used, Instant::now()));
            }
            if t.elapsed() > Duration::from_secs(120) {
                // No HiGHS thread seen: stop the solve, and fail below.
                setter.store(true, std::sync::atomic::Ordering::Relaxed);
                return None;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        None
    });
    let mut out = solve(
        &inst,
        &MilpConfig {
            control: Control {
                interrupt: Some(flag),
                ..Default::default()
            },
            warm_start: epc.tree.clone(),
            solver_log: std::env::var("DBG").is_ok(),
            stop_grace: grace,
            ..Default::default()
        },
    )
    .unwrap();
    let end = Instant::now();
    returned.store(true, std::sync::atomic::Ordering::Relaxed);
    let (set_at, set_when) = when
        .join()
        .unwrap()
        .expect("HiGHS ran 2 s of CPU before the solve returned");
    out.verify(&inst, 1e-6).unwrap();
    let wall = (end - set_when).as_secs_f64();
    (out, set_at, wall, epc.value.unwrap())
}

#[test]
fn an_interrupt_during_highs_stops_it_with_status_interrupted() {
    let _one = watched();
    // A grace far longer than HiGHS needs: HiGHS itself must stop (the
    // time-limit trick), not be left behind.
    let (out, set_at, _, epc) = interrupted_in_presolve(Duration::from_secs(30));
    assert_eq!(out.stats["highs_left_behind"], 0.0, "{:?}", out.stats);
    let late = Duration::from_secs_f64(out.stats["highs_cpu_s"]).saturating_sub(set_at);
    assert!(
        // HiGHS polls the stop between its own work units: 0.3-0.45 s of
        // CPU were seen alone, 1.52 s once in the whole suite on two busy
        // cores, against more than 10 s of presolve left.
        late < Duration::from_millis(3000),
        "stopped after {late:?} of CPU after the flag"
    );
    assert_eq!(out.status, Status::Interrupted);
    assert!(out.stats["highs_s"] > 0.0, "HiGHS ran: {:?}", out.stats);
    assert!(out.value.unwrap() <= epc * (1.0 + 1e-9));
}

#[test]
fn an_interrupt_that_highs_does_not_obey_within_the_grace_leaves_it_behind() {
    let _one = watched();
    // No grace: the solve answers at the first look after the trick, while
    // HiGHS (which needs 0.3-0.45 s of CPU to stop) is still at work.
    let (out, _, wall, epc) = interrupted_in_presolve(Duration::ZERO);
    assert_eq!(out.stats["highs_left_behind"], 1.0, "{:?}", out.stats);
    // Its CPU is not known (its thread still runs): no figure, not a 0.
    assert!(!out.stats.contains_key("highs_cpu_s"), "{:?}", out.stats);
    assert_eq!(out.status, Status::Interrupted);
    assert!(wall < 1.0, "answered {wall} s after the flag");
    // The answer is the warm start, with the trivial bound.
    assert!((out.value.unwrap() - epc).abs() <= 1e-9 * epc);
    assert_eq!(out.lower_bound, Some(0.0));
    // HiGHS stops on its own at its next time check and is counted down.
    let t = Instant::now();
    while diagseq_milp::left_running() > 0 {
        assert!(t.elapsed() < Duration::from_secs(60), "HiGHS never stopped");
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(diagseq_milp::ever_left_behind());
}

/// The interrupt watcher must not change or slow a solve that is never
/// interrupted: the same search (single-threaded HiGHS with a fixed seed is
/// deterministic without a time limit) in about the same CPU time (with
/// the flag, this thread's, which builds the model and waits, and that of
/// HiGHS's own thread; without it, this thread's).
#[test]
fn an_unset_interrupt_flag_changes_nothing() {
    let _one = watched();
    let inst = generate(&GeneratorConfig::new(5, 6, 1), 1).unwrap();
    let warm_start = diagseq_search::ls(&inst, Default::default()).tree;
    let tid = std::fs::read_link("/proc/thread-self").expect("Linux's /proc/thread-self");
    let tid = tid
        .file_name()
        .expect("a task id")
        .to_string_lossy()
        .into_owned();
    let run = |interrupt: Option<Arc<AtomicBool>>| {
        let watched = interrupt.is_some();
        let before = thread_cpu(&tid);
        let cfg = MilpConfig {
            control: Control {
                interrupt,
                ..Default::default()
            },
            warm_start: warm_start.clone(),
            ..Default::default()
        };
        let out = solve(&inst, &cfg).unwrap();
        let own = thread_cpu(&tid).saturating_sub(before);
        let highs = Duration::from_secs_f64(out.stats["highs_cpu_s"]);
        (out, if watched { own + highs } else { own })
    };
    let (plain, plain_cpu) = run(None);
    let (watched, watched_cpu) = run(Some(Arc::new(AtomicBool::new(false))));
    assert_eq!(watched.status, Status::Optimal);
    assert_eq!(watched.value, plain.value);
    assert_eq!(watched.stats["nodes"], plain.stats["nodes"]);
    assert!(
        watched_cpu <= plain_cpu.mul_f64(1.5) + Duration::from_millis(500),
        "{watched_cpu:?} of CPU watched against {plain_cpu:?} unwatched"
    );
}

/// A model far too large to build in the time left (4,096 faults: about
/// 10^9 columns) is not started: the answer comes within the limit, with
/// no tree of its own (the caller's warm start, if any, else none). The size estimate
/// counts the K^2 / 2 pairs' differing tasks without an allocation each:
/// with one it took 3.4 s here, over a 1 s limit.
#[test]
fn a_model_too_large_for_the_time_left_is_refused_within_the_limit() {
    let mut g = GeneratorConfig::new(60, 4096, 3);
    g.fail_density = 0.2;
    let inst = generate(&g, 1).unwrap();
    let limit = Duration::from_millis(1000);
    let start = Instant::now();
    let out = solve(&inst, &limited(limit)).unwrap();
    let took = start.elapsed();
    assert!(took < limit * 2, "a limit of {limit:?} took {took:?}");
    // No warm start was given: no tree, status no_solution.
    assert_eq!(out.status, Status::NoSolution);
    assert!(out.tree.is_none() && out.lower_bound.is_none());
}

/// The state-graph model counts its states under the deadline: at 200x400
/// with a cap of 5 M states the count ran 11 s past a 2 s limit before
/// the cap refused it; now the limit stops it (no warm start: no tree).
#[test]
fn the_state_graph_is_counted_within_the_time_limit() {
    let inst = generate(&GeneratorConfig::new(200, 400, 4), 1).unwrap();
    let limit = Duration::from_millis(1000);
    let mut cfg = limited(limit);
    cfg.model = Model::StateGraph;
    cfg.state_cap = 5_000_000;
    let start = Instant::now();
    let out = solve(&inst, &cfg).unwrap();
    let took = start.elapsed();
    assert!(took < limit * 2, "a limit of {limit:?} took {took:?}");
    assert_eq!(out.status, Status::NoSolution);
    assert!(out.tree.is_none());
}
