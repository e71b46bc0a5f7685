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
    let _one = WATCHED.lock().unwrap_or_else(|e| e.into_inner());
    let inst = generate(&GeneratorConfig::new(10, 10, 1), 2).unwrap();
    let start_tree = diagseq_search::ls(&inst, Default::default()).tree.unwrap();
    let limit = Duration::from_secs(2);
    let t = Instant::now();
    let out = solve(
        &inst,
        &MilpConfig {
            warm_start: Some(start_tree),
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
    let e = evaluate(&inst, out.tree.as_ref().unwrap()).unwrap();
    assert!(out.lower_bound.unwrap() <= e.expected_duration);
}

#[test]
fn a_mip_start_is_used_the_incumbent_is_no_worse_than_the_start() {
    let _one = WATCHED.lock().unwrap_or_else(|e| e.into_inner());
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
/// tests that hold [`WATCHED`] start such a thread, so there is at most one.
fn highs_cpu() -> Option<Duration> {
    let tasks = std::fs::read_dir("/proc/self/task").expect("Linux's /proc/self/task");
    tasks.flatten().find_map(|t| {
        let comm = std::fs::read_to_string(t.path().join("comm")).ok()?;
        (comm.trim_end() == "highs").then(|| thread_cpu(&t.file_name().to_string_lossy()))
    })
}

/// Held by the tests that solve with an interrupt flag or a deadline (see
/// [`highs_cpu`]).
static WATCHED: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn an_interrupt_during_highs_stops_it_with_status_interrupted() {
    let _one = WATCHED.lock().unwrap_or_else(|e| e.into_inner());
    let inst = generate(&GeneratorConfig::new(20, 30, 1), 5).unwrap();
    let epc = diagseq_search::epc(&inst);
    let flag = Arc::new(AtomicBool::new(false));
    let setter = flag.clone();
    let returned = Arc::new(AtomicBool::new(false));
    let watcher_returned = returned.clone();
    // Timed in HiGHS's thread's CPU seconds, so that a loaded machine
    // (other tests, other builds) moves neither the trigger nor the check:
    // the flag is set after 2 s of HiGHS's CPU, when HiGHS is in its
    // presolve (over 10 s of CPU here), which never calls the interrupt
    // callback (the time-limit trick stops it). The last CPU reading before
    // the solve returns tells how much HiGHS ran after the flag.
    let when = std::thread::spawn(move || {
        let mut set_at = None;
        let mut last = Duration::ZERO;
        while !watcher_returned.load(std::sync::atomic::Ordering::Relaxed) {
            if let Some(used) = highs_cpu() {
                last = used;
                if set_at.is_none() && used >= Duration::from_secs(2) {
                    setter.store(true, std::sync::atomic::Ordering::Relaxed);
                    set_at = Some(used);
                }
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        (set_at, last)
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
            ..Default::default()
        },
    )
    .unwrap();
    returned.store(true, std::sync::atomic::Ordering::Relaxed);
    let (set_at, last) = when.join().unwrap();
    let set_at = set_at.expect("HiGHS ran 2 s of CPU before the solve returned");
    let late = last.saturating_sub(set_at);
    assert!(
        // HiGHS polls the stop between its own work units (0.3-0.45 s of
        // CPU were seen), or is left behind after a grace of 0.3 s of wall
        // time, against more than 10 s of presolve left.
        late < Duration::from_millis(1500),
        "stopped after {late:?} of CPU after the flag"
    );
    assert_eq!(out.status, Status::Interrupted);
    assert!(out.stats["highs_s"] > 0.0, "HiGHS ran: {:?}", out.stats);
    out.verify(&inst, 1e-6).unwrap();
    assert!(out.value.unwrap() <= epc.value.unwrap() * (1.0 + 1e-9));
}

/// The interrupt watcher must not change or slow a solve that is never
/// interrupted: the same search (single-threaded HiGHS with a fixed seed is
/// deterministic without a time limit) in about the same CPU time (with
/// the flag, this thread's, which builds the model and waits, and HiGHS's
/// thread's, sampled every 2 ms; without it, this thread's).
#[test]
fn an_unset_interrupt_flag_changes_nothing() {
    let _one = WATCHED.lock().unwrap_or_else(|e| e.into_inner());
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
        let done = Arc::new(AtomicBool::new(false));
        let sampler_done = done.clone();
        let sampler = std::thread::spawn(move || {
            let mut last = Duration::ZERO;
            while !sampler_done.load(std::sync::atomic::Ordering::Relaxed) {
                last = highs_cpu().unwrap_or(last);
                std::thread::sleep(Duration::from_millis(2));
            }
            last
        });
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
        done.store(true, std::sync::atomic::Ordering::Relaxed);
        let highs = sampler.join().unwrap();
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
