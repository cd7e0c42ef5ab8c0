//! Progress on stderr for long jobs: a spinner with the current step when stderr is a terminal,
//! nothing otherwise (so logs and CI output stay clean).

use indicatif::{ProgressBar, ProgressStyle};
use lmisyn::lmi::{LmiProblem, SolveStatus, SolverSettings};
use lmisyn::synth::SynthObserver;
use std::io::IsTerminal;
use std::path::PathBuf;

/// Shows synthesis progress and optionally records every SDP.
pub struct SynthProgress {
    bar: Option<ProgressBar>,
    dump_dir: Option<PathBuf>,
    solves: usize,
    lo: Option<f64>,
    hi: Option<f64>,
    active: usize,
    pub dump_errors: Vec<String>,
    /// Print one line per SDP solve on stderr.
    pub trace: bool,
}

impl SynthProgress {
    pub fn new(quiet: bool, dump_dir: Option<PathBuf>) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new_spinner();
            b.set_style(
                ProgressStyle::with_template("{spinner} [{elapsed}] {msg}").expect("template"),
            );
            b.enable_steady_tick(std::time::Duration::from_millis(120));
            b
        });
        SynthProgress {
            bar,
            dump_dir,
            solves: 0,
            lo: None,
            hi: None,
            active: 0,
            dump_errors: Vec::new(),
            trace: false,
        }
    }

    fn show(&self, what: &str) {
        if let Some(b) = &self.bar {
            let f = |v: Option<f64>| v.map(|g| format!("{g:.6}")).unwrap_or_else(|| "?".into());
            b.set_message(format!(
                "SDP {} ({what}); gamma bracket [{}, {}]; {} active vertices",
                self.solves,
                f(self.lo),
                f(self.hi),
                self.active
            ));
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl SynthObserver for SynthProgress {
    fn before_solve(&mut self, label: &str, problem: &LmiProblem, settings: &SolverSettings) {
        self.solves += 1;
        self.show(label);
        if let Some(dir) = &self.dump_dir {
            let name: String = label
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
                .collect();
            let path = dir.join(format!("{:03}-{name}.json", self.solves));
            let r = std::fs::create_dir_all(dir).and_then(|_| {
                let clarabel = settings.to_clarabel().map_err(std::io::Error::other)?;
                let file = std::io::BufWriter::new(std::fs::File::create(&path)?);
                problem
                    .compile()
                    .write_json(file, &clarabel)
                    .map_err(std::io::Error::other)
            });
            if let Err(e) = r {
                self.dump_errors.push(format!("{}: {e}", path.display()));
            }
        }
    }

    fn after_solve(&mut self, label: &str, status: SolveStatus, iterations: u32, seconds: f64) {
        self.show(&format!("{label}: {status:?}"));
        if self.trace {
            let line = format!("SDP {:>3} [{} active] {label}: {status:?}, {iterations} iterations, {seconds:.3} s", self.solves, self.active);
            match &self.bar {
                Some(b) => b.println(line),
                None => eprintln!("{line}"),
            }
        }
    }

    fn bracket(&mut self, lo: Option<f64>, hi: Option<f64>) {
        self.lo = lo;
        self.hi = hi;
    }

    fn vertices_added(&mut self, _added: &[u64], active: usize) {
        self.active = active;
    }
}
