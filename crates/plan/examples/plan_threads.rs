//! Plans the default trajectory 1 000 times, alternately on rayon's global pool (two
//! threads on a two-core machine) and on a pool of one thread, and prints the least,
//! the 10th-percentile and the median time of each: on a shared machine whose noise
//! moves criterion's means by tens of percent, the two side by side in one window of
//! time say what the second thread buys.
//!
//! ```text
//! cargo run --release -p plan --example plan_threads
//! ```

use std::time::Instant;

fn main() {
    let cell = plan::Cell::default();
    let req = plan::PlanRequest::default();
    let one = match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
        Ok(pool) => pool,
        Err(e) => {
            eprintln!("no one-thread pool: {e}");
            std::process::exit(1);
        }
    };
    let run = || match plan::plan(&cell, &req) {
        Ok(p) => drop(std::hint::black_box(p)),
        Err(e) => {
            eprintln!("the default plan failed: {e}");
            std::process::exit(1);
        }
    };
    let (mut pooled, mut single) = (Vec::new(), Vec::new());
    for i in 0..1000 {
        let t = Instant::now();
        if i % 2 == 0 {
            run();
            pooled.push(t.elapsed().as_secs_f64() * 1e3);
        } else {
            one.install(run);
            single.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    for (name, mut v) in [("global pool", pooled), ("one thread", single)] {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        println!(
            "{name}: least {:.3} ms, 10th percentile {:.3} ms, median {:.3} ms",
            v[0],
            v[n / 10],
            v[n / 2]
        );
    }
}
