//! Plans the default trajectory N times, for counting instructions per plan under
//! valgrind (noise-free, unlike wall time on a shared VM):
//!
//! ```text
//! cargo build --release -p plan --example plan_count
//! for n in 1 2; do valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!   target/release/examples/plan_count $n; done   # Ir(2) − Ir(1) per plan
//! ```

use plan::{Cell, PlanRequest};
use std::hint::black_box;

fn main() {
    let n = std::env::args()
        .nth(1)
        .and_then(|n| n.parse::<usize>().ok())
        .unwrap_or(1);
    let cell = Cell::default();
    let req = PlanRequest::default();
    for _ in 0..n {
        match plan::plan(black_box(&cell), black_box(&req)) {
            Ok(p) => drop(black_box(p)),
            Err(e) => {
                eprintln!("the default plan failed: {e}");
                std::process::exit(1);
            }
        }
    }
}
