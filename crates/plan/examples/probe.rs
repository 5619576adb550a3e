use std::time::Instant;
fn main() {
    let cell = plan::Cell::default();
    let req = plan::PlanRequest::default();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for i in 0..1000 {
        let t = Instant::now();
        if i % 2 == 0 { std::hint::black_box(plan::plan(&cell, &req).unwrap()); } else { one.install(|| std::hint::black_box(plan::plan(&cell, &req).unwrap())); }
        let e = t.elapsed().as_secs_f64() * 1e3;
        if i % 2 == 0 { a.push(e) } else { b.push(e) }
    }
    for (n, mut v) in [("two threads", a), ("one thread", b)] { v.sort_by(f64::total_cmp); println!("{n}: min {:.3} p10 {:.3} median {:.3} ms", v[0], v[50], v[250]); }
}
