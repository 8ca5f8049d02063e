//! The FMI 2.0 call-sequence fuzzer and the memory test, run by CI (`cargo test --release
//! --workspace`) for a bounded time.
//!
//! [`call_sequences_never_crash_hang_or_lie`] runs seeds 1..=`FMU_FUZZ_SEEDS` (default 100),
//! `FMU_FUZZ_CALLS` fuzzed calls each (default 12,000: 1.2 M calls), in batches of
//! `FMU_FUZZ_BATCH` seeds (default 5), each batch in a child process (this test binary, running
//! the ignored test [`fuzz_child`]), `FMU_FUZZ_JOBS` children at a time (default: the number of
//! cores). A child that crashes or hangs (a watchdog aborts it when one call takes longer than
//! `FMU_FUZZ_TIMEOUT_MS`, default 10,000) is reported with its seed and the trace of the calls
//! that led there (the seed is re-run alone with tracing); the remaining seeds of its batch
//! still run. What each call is checked against is in `fuzzer/mod.rs`.
//!
//! [`no_memory_growth_over_instantiate_free_cycles`] runs `FMU_FUZZ_CYCLES` (default 100,000)
//! instantiate → initialise → step → get/serialize/deserialize/set FMU states (two left
//! outstanding) → free cycles in a child process and requires the heap in use (glibc
//! `mallinfo2`) and the resident set (`/proc/self/statm`) not to grow.
//!
//! Longer runs, e.g. 2,000 seeds of 20,000 calls, or one seed with a trace of every call:
//!
//! ```sh
//! FMU_FUZZ_SEEDS=2000 FMU_FUZZ_CALLS=20000 cargo test --release -p suspension-fmu --test fuzz -- --nocapture
//! FMU_FUZZ_FIRST_SEED=1234 FMU_FUZZ_SEEDS=1 FMU_FUZZ_TRACE=1 cargo test --release -p suspension-fmu --test fuzz call_sequences -- --nocapture
//! ```

mod common;
mod fuzzer;

use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.trim().replace('_', "").parse().ok())
        .unwrap_or(default)
}

struct Config {
    first: u64,
    seeds: u64,
    calls: u64,
    batch: usize,
    jobs: usize,
    timeout_ms: u64,
    trace: bool,
}

impl Config {
    fn from_env() -> Self {
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        Self {
            first: env_u64("FMU_FUZZ_FIRST_SEED", 1),
            seeds: env_u64("FMU_FUZZ_SEEDS", 100),
            calls: env_u64("FMU_FUZZ_CALLS", 12_000),
            batch: env_u64("FMU_FUZZ_BATCH", 5).max(1) as usize,
            jobs: env_u64("FMU_FUZZ_JOBS", cores as u64).max(1) as usize,
            timeout_ms: env_u64("FMU_FUZZ_TIMEOUT_MS", 10_000),
            trace: std::env::var_os("FMU_FUZZ_TRACE").is_some(),
        }
    }
}

/// What a child printed and how it ended.
struct ChildRun {
    stdout: Vec<String>,
    stderr: Vec<String>,
    status: Option<std::process::ExitStatus>,
    killed: bool,
}

/// Runs the ignored test `test` of this binary in a child with `envs`, killing it after
/// `limit`.
fn run_child(test: &str, envs: &[(&str, String)], limit: Duration) -> ChildRun {
    let exe = std::env::current_exe().unwrap();
    let mut cmd = Command::new(exe);
    cmd.args([
        test,
        "--exact",
        "--ignored",
        "--nocapture",
        "--test-threads=1",
    ])
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    for (k, v) in envs {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().expect("spawn the fuzz child");
    let out = child.stdout.take().unwrap();
    let err = child.stderr.take().unwrap();
    let out_t = std::thread::spawn(move || {
        BufReader::new(out)
            .lines()
            .map_while(Result::ok)
            .collect::<Vec<_>>()
    });
    // Keep only the tail of stderr (a trace can be long).
    let err_t = std::thread::spawn(move || {
        let mut tail = VecDeque::new();
        for l in BufReader::new(err).lines().map_while(Result::ok) {
            if tail.len() == 60 {
                tail.pop_front();
            }
            tail.push_back(l);
        }
        tail.into_iter().collect::<Vec<_>>()
    });
    let start = Instant::now();
    let mut killed = false;
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) if start.elapsed() > limit => {
                let _ = child.kill();
                killed = true;
                break child.wait().ok();
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(20)),
            Err(_) => break None,
        }
    };
    ChildRun {
        stdout: out_t.join().unwrap_or_default(),
        stderr: err_t.join().unwrap_or_default(),
        status,
        killed,
    }
}

#[derive(Default)]
struct Report {
    calls: u64,
    seeds_done: u64,
    failures: Vec<String>,
    stats: Option<fuzzer::Stats>,
}

/// The two engines: FMI 2.0 (child test `fuzz_child`) and FMI 3.0 (`fuzz3_child`).
#[derive(Clone, Copy, PartialEq)]
enum Engine {
    Fmi2,
    Fmi3,
}

impl Engine {
    fn child(self) -> &'static str {
        match self {
            Engine::Fmi2 => "fuzz_child",
            Engine::Fmi3 => "fuzz3_child",
        }
    }
    fn functions(self) -> &'static [&'static str] {
        match self {
            Engine::Fmi2 => fuzzer::FUNCTIONS,
            Engine::Fmi3 => fuzzer::fmi3::FUNCTIONS3,
        }
    }
}

fn run_batch_of(engine: Engine, cfg: &Config, seeds: &[u64], report: &Mutex<Report>) {
    if seeds.is_empty() {
        return;
    }
    let list: Vec<String> = seeds.iter().map(u64::to_string).collect();
    let envs = [
        ("FMU_FUZZ_CHILD_SEEDS", list.join(",")),
        ("FMU_FUZZ_CALLS", cfg.calls.to_string()),
        ("FMU_FUZZ_TIMEOUT_MS", cfg.timeout_ms.to_string()),
    ];
    let mut envs = envs.to_vec();
    if cfg.trace {
        envs.push(("FMU_FUZZ_TRACE", "1".into()));
    }
    // Generous: the per-call watchdog is what catches a hang.
    let limit = Duration::from_secs(120 + seeds.len() as u64 * (cfg.calls / 1000 + 10));
    let run = run_child(engine.child(), &envs, limit);
    let mut started = None;
    let mut done = Vec::new();
    let mut failures = Vec::new();
    let mut calls = 0;
    let mut stats = fuzzer::Stats::with_len(engine.functions().len());
    for l in &run.stdout {
        // libtest may print "test fuzz_child ... " on the same line as the first marker.
        let Some(at) = l.find("FUZZ-") else { continue };
        let l = &l[at..];
        let mut w = l.splitn(4, ' ');
        match w.next() {
            Some("FUZZ-SEED-START") => started = w.next().and_then(|s| s.parse::<u64>().ok()),
            Some("FUZZ-SEED-DONE") => {
                let seed: u64 = w.next().unwrap().parse().unwrap();
                calls += w.next().unwrap().parse::<u64>().unwrap();
                stats.add_encoded(w.next().unwrap_or(""));
                done.push(seed);
            }
            Some("FUZZ-VIOLATION") => failures.push(format!(
                "VIOLATION {}",
                l["FUZZ-VIOLATION ".len()..].replace(" ⏎ ", "\n")
            )),
            Some("FUZZ-HANG") => failures.push(format!("HANG: {l}")),
            _ => {}
        }
    }
    let unfinished = started.filter(|s| !done.contains(s));
    let clean = run.status.is_some_and(|s| s.success()) && unfinished.is_none();
    if !clean {
        let seed = unfinished.or(started);
        let how = if run.killed {
            "was killed after the batch time limit (hang)".to_string()
        } else if run.stdout.iter().any(|l| l.contains("FUZZ-HANG")) {
            "hung (watchdog)".to_string()
        } else {
            format!("crashed: {:?}", run.status)
        };
        // Re-run the seed alone with a trace of every call.
        let trace = seed.map(|s| {
            let r = run_child(
                engine.child(),
                &[
                    ("FMU_FUZZ_CHILD_SEEDS", s.to_string()),
                    ("FMU_FUZZ_CALLS", cfg.calls.to_string()),
                    ("FMU_FUZZ_TIMEOUT_MS", cfg.timeout_ms.to_string()),
                    ("FMU_FUZZ_TRACE", "1".into()),
                ],
                limit,
            );
            r.stderr.join("\n    ")
        });
        failures.push(format!(
            "seed {seed:?}: the child {how}; stderr tail of the traced re-run:\n    {}",
            trace.unwrap_or_default()
        ));
    }
    {
        let mut r = report.lock().unwrap();
        r.calls += calls;
        r.seeds_done += done.len() as u64;
        r.failures.extend(failures);
        let total = r
            .stats
            .get_or_insert_with(|| fuzzer::Stats::with_len(engine.functions().len()));
        for (a, b) in total.per_fn.iter_mut().zip(&stats.per_fn) {
            for k in 0..3 {
                a[k] += b[k];
            }
        }
    }
    if !clean {
        // Go on with the seeds after the one that failed.
        let rest: Vec<u64> = match unfinished.or(started) {
            Some(s) => seeds.iter().copied().filter(|&x| x > s).collect(),
            None => Vec::new(),
        };
        run_batch_of(engine, cfg, &rest, report);
    }
}

/// The functions a source file of the FMU exports (`fmu/src/exports.rs`: FMI 2.0,
/// `fmu/src/fmi3/exports.rs`: FMI 3.0, whose typed getters and setters a macro writes).
fn exported_functions(src: &str) -> Vec<String> {
    let mut names: Vec<String> = src
        .lines()
        .flat_map(|l| {
            let l = l.trim_start();
            let rest = l
                .strip_prefix("pub unsafe extern \"C\" fn ")
                .or_else(|| l.strip_prefix("pub extern \"C\" fn "));
            match rest {
                // A macro's template (`fn $get(`): its names are in the invocation.
                Some(r) if r.starts_with('$') => Vec::new(),
                Some(r) => vec![r.split('(').next().unwrap_or_default().to_string()],
                // An invocation line of `no_variables!`: `fmi3GetX, GET, "what": (…`.
                None if l.starts_with("fmi3")
                    && (l.contains(", GET, ") || l.contains(", SET, ")) =>
                {
                    vec![l.split(',').next().unwrap_or_default().to_string()]
                }
                // An invocation line of the typed getters and setters: `fmi3GetX, fmi3SetX: T;`
                None if l.starts_with("fmi3") && l.ends_with(';') && l.contains(": ") => l
                    .split(':')
                    .next()
                    .unwrap_or_default()
                    .split(", ")
                    .map(str::to_string)
                    .collect(),
                None => Vec::new(),
            }
        })
        .collect();
    names.sort();
    names
}

#[test]
fn call_sequences_never_crash_hang_or_lie() {
    let mut fuzzed: Vec<String> = fuzzer::FUNCTIONS.iter().map(|s| s.to_string()).collect();
    fuzzed.sort();
    assert_eq!(
        fuzzed,
        exported_functions(include_str!("../src/exports.rs")),
        "the fuzzer must drive every exported function"
    );
    drive(Engine::Fmi2);
}

#[test]
fn fmi3_call_sequences_never_crash_hang_or_lie() {
    let mut fuzzed: Vec<String> = fuzzer::fmi3::FUNCTIONS3
        .iter()
        .map(|s| s.to_string())
        .collect();
    fuzzed.sort();
    assert_eq!(
        fuzzed,
        exported_functions(include_str!("../src/fmi3/exports.rs")),
        "the FMI 3.0 fuzzer must drive every exported fmi3 function"
    );
    drive(Engine::Fmi3);
}

/// Runs the seeds of the configuration in child processes and reports.
fn drive(engine: Engine) {
    let cfg = Config::from_env();
    let seeds: Vec<u64> = (cfg.first..cfg.first + cfg.seeds).collect();
    let queue: Mutex<VecDeque<Vec<u64>>> =
        Mutex::new(seeds.chunks(cfg.batch).map(<[u64]>::to_vec).collect());
    let report = Mutex::new(Report::default());
    let t0 = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..cfg.jobs {
            s.spawn(|| loop {
                let Some(batch) = queue.lock().unwrap().pop_front() else {
                    break;
                };
                run_batch_of(engine, &cfg, &batch, &report);
            });
        }
    });
    let secs = t0.elapsed().as_secs_f64();
    let r = report.into_inner().unwrap();
    let version = if engine == Engine::Fmi3 { "3" } else { "2" };
    println!(
        "fuzzer (FMI {version}.0): seeds {}..{} ({} done), {} calls in {secs:.1} s = {:.0} calls/s over {} jobs",
        cfg.first,
        cfg.first + cfg.seeds - 1,
        r.seeds_done,
        r.calls,
        r.calls as f64 / secs,
        cfg.jobs
    );
    if let Some(stats) = &r.stats {
        println!(
            "{:<36} {:>10} {:>10} {:>8}",
            "function",
            format!("fmi{version}OK"),
            format!("fmi{version}Error"),
            "other"
        );
        for (name, [ok, err, other]) in engine.functions().iter().zip(&stats.per_fn) {
            println!("{name:<36} {ok:>10} {err:>10} {other:>8}");
        }
    }
    let test = if engine == Engine::Fmi3 {
        "fmi3_call_sequences"
    } else {
        "call_sequences"
    };
    assert!(
        r.failures.is_empty(),
        "{} failure(s):\n{}\nreproduce one seed with FMU_FUZZ_FIRST_SEED=<seed> FMU_FUZZ_SEEDS=1 \
         FMU_FUZZ_TRACE=1 cargo test --release -p suspension-fmu --test fuzz {test} -- --nocapture",
        r.failures.len(),
        r.failures.join("\n\n")
    );
    let expected = cfg.seeds * cfg.calls;
    assert_eq!(r.calls, expected, "every seed ran all its calls");
}

/// The FMI 3.0 child's entry point: runs the seeds of `FMU_FUZZ_CHILD_SEEDS` (nothing
/// without it).
#[test]
#[ignore = "run in a child process by fmi3_call_sequences_never_crash_hang_or_lie"]
fn fuzz3_child() {
    if std::env::var("FMU_FUZZ_CHILD_SEEDS").is_err() {
        return;
    }
    let api = fuzzer::fmi3::Api3::load(&common::library_path());
    run_child_seeds(|seed, calls, trace| {
        let mut f = fuzzer::fmi3::Fuzzer3::new(&api, seed, trace);
        let result = f.run(calls);
        (result, f.stats.calls, f.stats.encode())
    });
}

/// A child's loop over the seeds of `FMU_FUZZ_CHILD_SEEDS` (nothing without it), both
/// engines: `run(seed, calls, trace)` gives (result, calls made, encoded statistics), and the
/// `FUZZ-SEED-…` lines the parent reads are printed.
fn run_child_seeds<S: std::fmt::Display>(
    mut run: impl FnMut(u64, u64, bool) -> (Result<(), String>, u64, S),
) {
    let Ok(seeds) = std::env::var("FMU_FUZZ_CHILD_SEEDS") else {
        return;
    };
    let calls = env_u64("FMU_FUZZ_CALLS", 12_000);
    let trace = std::env::var_os("FMU_FUZZ_TRACE").is_some();
    fuzzer::start_watchdog(Duration::from_millis(env_u64(
        "FMU_FUZZ_TIMEOUT_MS",
        10_000,
    )));
    let mut stdout = std::io::stdout();
    for seed in seeds
        .split(',')
        .filter_map(|s| s.trim().parse::<u64>().ok())
    {
        writeln!(stdout, "FUZZ-SEED-START {seed}").unwrap();
        stdout.flush().unwrap();
        let (result, done, stats) = run(seed, calls, trace);
        if let Err(e) = &result {
            writeln!(stdout, "FUZZ-VIOLATION {}", e.replace('\n', " ⏎ ")).unwrap();
        }
        writeln!(
            stdout,
            "FUZZ-SEED-DONE {seed} {} {stats}",
            if result.is_ok() { calls } else { done }
        )
        .unwrap();
        stdout.flush().unwrap();
    }
}

/// A child's entry point: runs the seeds of `FMU_FUZZ_CHILD_SEEDS` (nothing without it).
#[test]
#[ignore = "run in a child process by call_sequences_never_crash_hang_or_lie"]
fn fuzz_child() {
    if std::env::var("FMU_FUZZ_CHILD_SEEDS").is_err() {
        return;
    }
    let api = fuzzer::Api::load(&common::library_path());
    run_child_seeds(|seed, calls, trace| {
        let mut f = fuzzer::Fuzzer::new(&api, seed, trace);
        let result = f.run(calls);
        (result, f.stats.calls, f.stats.encode())
    });
}

// ---------------------------------------------------------------------------------------------
// Memory.

/// One instantiate → … → free cycle that leaves two FMU states outstanding at the free.
fn memory_cycle(api: &fuzzer::Api, k: u64, sink: &fuzzer::Sink) {
    use std::ffi::{c_char, c_void, CString};
    use suspension_fmu::fmi2::Fmi2CallbackFunctions;
    let descs = fuzzer::descriptions();
    // The three physical models (the controller has no road or damper input to drive).
    let model = (k % fuzzer::fmi3::N_MODELS3 as u64) as usize;
    let guid = CString::new(descs[model].guid.clone()).unwrap();
    let name = CString::new(format!("mem{k}")).unwrap();
    let cb = Fmi2CallbackFunctions {
        logger: fuzzer_logger(),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: sink as *const fuzzer::Sink as *mut c_void,
    };
    let ok = fuzzer::OK;
    // A damper (the passive car's is the parameter c4) and a displacement input.
    let d = &descs[model];
    let vr_c1 = d.vr("c1").or_else(|| d.vr("c4")).unwrap() as u32;
    let vr_x = d.vr("x").or_else(|| d.vr("x_chassis")).unwrap() as u32;
    // SAFETY: valid strings, callbacks, handles, arrays and out pointers throughout.
    unsafe {
        let c = (api.fmi2Instantiate)(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            (k % 7 == 0) as i32,
        );
        assert!(!c.is_null());
        assert_eq!((api.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 1, 10.0), ok);
        let c1 = 1000.0 + (k % 100) as f64;
        assert_eq!((api.fmi2SetReal)(c, &vr_c1, 1, &c1), ok);
        assert_eq!((api.fmi2EnterInitializationMode)(c), ok);
        assert_eq!((api.fmi2ExitInitializationMode)(c), ok);
        assert_eq!((api.fmi2SetReal)(c, &vr_x, 1, &0.01), ok);
        let h = 1e-3 * (1 + k % 3) as f64;
        assert_eq!((api.fmi2DoStep)(c, 0.0, h, 0), ok);
        let mut s1: *mut c_void = std::ptr::null_mut();
        let mut s2: *mut c_void = std::ptr::null_mut();
        let mut s3: *mut c_void = std::ptr::null_mut();
        assert_eq!((api.fmi2GetFMUstate)(c, &mut s1), ok);
        assert_eq!((api.fmi2GetFMUstate)(c, &mut s2), ok);
        assert_eq!((api.fmi2FreeFMUstate)(c, &mut s1), ok);
        let mut n = 0usize;
        assert_eq!((api.fmi2SerializedFMUstateSize)(c, s2, &mut n), ok);
        let mut buf = vec![0u8; n];
        assert_eq!(
            (api.fmi2SerializeFMUstate)(c, s2, buf.as_mut_ptr() as *mut c_char, n),
            ok
        );
        assert_eq!(
            (api.fmi2DeSerializeFMUstate)(c, buf.as_ptr() as *const c_char, n, &mut s3),
            ok
        );
        assert_eq!((api.fmi2SetFMUstate)(c, s3), ok);
        // A refused call (logged).
        assert_eq!((api.fmi2SetReal)(c, &vr_x, 1, &1e308), fuzzer::ERROR);
        if k % 3 == 0 {
            assert_eq!((api.fmi2Reset)(c), ok);
        }
        (api.fmi2FreeInstance)(c);
        if k % 5 == 0 {
            // Double free and use after free: refused, nothing read.
            (api.fmi2FreeInstance)(c);
            assert_eq!((api.fmi2DoStep)(c, h, h, 0), fuzzer::ERROR);
            assert_eq!((api.fmi2SetFMUstate)(c, s2), fuzzer::ERROR);
        }
    }
}

fn fuzzer_logger() -> suspension_fmu::fmi2::Fmi2CallbackLogger {
    // The fuzzer's logger counts messages.
    unsafe extern "C" fn count(
        env: *mut std::ffi::c_void,
        _: *const std::ffi::c_char,
        _: i32,
        _: *const std::ffi::c_char,
        _: *const std::ffi::c_char,
        _: *const std::ffi::c_char,
    ) {
        // SAFETY: the environment is the Sink the test keeps alive.
        let sink = unsafe { &*(env as *const fuzzer::Sink) };
        sink.messages
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
    // SAFETY: one variadic pointer argument travels like a fixed one on x86-64 System V.
    unsafe {
        std::mem::transmute::<*const (), suspension_fmu::fmi2::Fmi2CallbackLogger>(
            count as *const (),
        )
    }
}

#[test]
#[ignore = "run in a child process by no_memory_growth_over_instantiate_free_cycles"]
fn memory_child() {
    let Ok(cycles) = std::env::var("FMU_FUZZ_MEMORY_CYCLES") else {
        return;
    };
    let api = fuzzer::Api::load(&common::library_path());
    let sink = fuzzer::Sink::default();
    measure_memory(
        &cycles,
        |k| memory_cycle(&api, k, &sink),
        || sink.messages.load(std::sync::atomic::Ordering::Relaxed),
    );
}

/// The memory child's measurement (both versions): `cycles` cycles after 2,000 warm-up
/// ones, printing the `FUZZ-MEMORY` line [`check_memory`] reads.
fn measure_memory(cycles: &str, mut cycle: impl FnMut(u64), messages: impl Fn() -> u64) {
    let cycles: u64 = cycles.parse().unwrap();
    let warm = 2_000;
    for k in 0..warm {
        cycle(k);
    }
    let (heap0, rss0) = (fuzzer::heap_in_use(), fuzzer::rss());
    let t = Instant::now();
    for k in warm..warm + cycles {
        cycle(k);
    }
    let (heap1, rss1) = (fuzzer::heap_in_use(), fuzzer::rss());
    println!(
        "FUZZ-MEMORY {cycles} {} {} {rss0} {rss1} {:.3} {}",
        heap0.map_or(-1, |h| h as i64),
        heap1.map_or(-1, |h| h as i64),
        t.elapsed().as_secs_f64(),
        messages()
    );
}

#[test]
fn no_memory_growth_over_instantiate_free_cycles() {
    check_memory("memory_child");
}

/// Runs the memory child `child` and requires neither the heap in use nor the RSS to grow.
fn check_memory(child: &str) {
    let cycles = env_u64("FMU_FUZZ_CYCLES", 100_000);
    let run = run_child(
        child,
        &[("FMU_FUZZ_MEMORY_CYCLES", cycles.to_string())],
        Duration::from_secs(600),
    );
    let line = run
        .stdout
        .iter()
        .find_map(|l| l.find("FUZZ-MEMORY ").map(|at| &l[at..]))
        .unwrap_or_else(|| {
            panic!(
                "the memory child failed ({:?}):\n{}\n{}",
                run.status,
                run.stdout.join("\n"),
                run.stderr.join("\n")
            )
        });
    let v: Vec<f64> = line
        .split_whitespace()
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect();
    let (heap0, heap1, rss0, rss1, secs) = (v[1], v[2], v[3], v[4], v[5]);
    println!(
        "{child}: {cycles} cycles in {secs:.1} s: heap in use {heap0} → {heap1} B ({:+} B), RSS {rss0} → {rss1} B ({:+} B), {} messages logged",
        heap1 - heap0,
        rss1 - rss0,
        v[6]
    );
    // The leak this guards against: ≈ 563 B per instance (56 MB over 10⁵ cycles).
    if heap0 >= 0.0 {
        assert!(
            heap1 - heap0 < 64.0 * 1024.0,
            "heap grew by {} B over {cycles} cycles",
            heap1 - heap0
        );
    }
    assert!(
        rss1 - rss0 < 4.0 * 1024.0 * 1024.0,
        "RSS grew by {} B over {cycles} cycles",
        rss1 - rss0
    );
}

/// One FMI 3.0 instantiate → … → free cycle (Co-Simulation or Model Exchange) that leaves two
/// FMU states outstanding at the free.
fn memory3_cycle(api: &fuzzer::fmi3::Api3, k: u64, sink: &fuzzer::fmi3::Sink3) {
    use std::ffi::{c_void, CString};
    let model = (k % 2) as usize;
    let me = k % 4 >= 2;
    let token = CString::new(fuzzer::fmi3::tokens()[model].clone()).unwrap();
    let name = CString::new(format!("mem3-{k}")).unwrap();
    let env = sink as *const fuzzer::fmi3::Sink3 as *mut c_void;
    let ok = fmi_types::fmi3::Fmi3Status::Ok;
    let vr_c1: u32 = if model == 0 { 1 } else { 0 };
    let vr_x: u32 = if model == 0 { 0 } else { 1 };
    let logging = k % 7 == 0;
    // SAFETY: valid strings, callback, handles, arrays and out pointers throughout.
    unsafe {
        let c = if me {
            (api.fmi3InstantiateModelExchange)(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                logging,
                env,
                Some(fuzzer::fmi3::logger3),
            )
        } else {
            (api.fmi3InstantiateCoSimulation)(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                logging,
                false,
                false,
                std::ptr::null(),
                0,
                env,
                Some(fuzzer::fmi3::logger3),
                None,
            )
        };
        assert!(!c.is_null());
        let c1 = 1000.0 + (k % 100) as f64;
        assert_eq!((api.fmi3SetFloat64)(c, &vr_c1, 1, &c1, 1), ok);
        assert_eq!(
            (api.fmi3EnterInitializationMode)(c, false, 0.0, 0.0, true, 10.0),
            ok
        );
        assert_eq!((api.fmi3ExitInitializationMode)(c), ok);
        assert_eq!((api.fmi3SetFloat64)(c, &vr_x, 1, &0.01, 1), ok);
        let h = 1e-3 * (1 + k % 3) as f64;
        if me {
            let mut f = [false; 5];
            let mut next = 0.0;
            let [a, b, d, e, g] = &mut f;
            assert_eq!(
                (api.fmi3UpdateDiscreteStates)(c, a, b, d, e, g, &mut next),
                ok
            );
            assert_eq!((api.fmi3EnterContinuousTimeMode)(c), ok);
            assert_eq!((api.fmi3SetTime)(c, h), ok);
        } else {
            let (mut e, mut t, mut r, mut last) = (false, false, false, 0.0);
            assert_eq!(
                (api.fmi3DoStep)(c, 0.0, h, false, &mut e, &mut t, &mut r, &mut last),
                ok
            );
        }
        let mut s1: *mut c_void = std::ptr::null_mut();
        let mut s2: *mut c_void = std::ptr::null_mut();
        let mut s3: *mut c_void = std::ptr::null_mut();
        assert_eq!((api.fmi3GetFMUState)(c, &mut s1), ok);
        assert_eq!((api.fmi3GetFMUState)(c, &mut s2), ok);
        assert_eq!((api.fmi3FreeFMUState)(c, &mut s1), ok);
        let mut n = 0usize;
        assert_eq!((api.fmi3SerializedFMUStateSize)(c, s2, &mut n), ok);
        let mut buf = vec![0u8; n];
        assert_eq!((api.fmi3SerializeFMUState)(c, s2, buf.as_mut_ptr(), n), ok);
        assert_eq!(
            (api.fmi3DeserializeFMUState)(c, buf.as_ptr(), n, &mut s3),
            ok
        );
        assert_eq!((api.fmi3SetFMUState)(c, s3), ok);
        // A refused call (logged).
        assert_eq!(
            (api.fmi3SetFloat64)(c, &vr_x, 1, &1e308, 1),
            fmi_types::fmi3::Fmi3Status::Error
        );
        if k % 3 == 0 {
            assert_eq!((api.fmi3Reset)(c), ok);
        }
        (api.fmi3FreeInstance)(c);
        if k % 5 == 0 {
            // Double free and use after free: refused, nothing read.
            (api.fmi3FreeInstance)(c);
            assert_eq!(
                (api.fmi3SetFMUState)(c, s2),
                fmi_types::fmi3::Fmi3Status::Error
            );
        }
    }
}

#[test]
#[ignore = "run in a child process by no_memory_growth_over_fmi3_instantiate_free_cycles"]
fn memory3_child() {
    let Ok(cycles) = std::env::var("FMU_FUZZ_MEMORY_CYCLES") else {
        return;
    };
    let api = fuzzer::fmi3::Api3::load(&common::library_path());
    let sink = fuzzer::fmi3::Sink3::default();
    measure_memory(
        &cycles,
        |k| memory3_cycle(&api, k, &sink),
        || sink.messages.load(std::sync::atomic::Ordering::Relaxed),
    );
}

#[test]
fn no_memory_growth_over_fmi3_instantiate_free_cycles() {
    check_memory("memory3_child");
}
