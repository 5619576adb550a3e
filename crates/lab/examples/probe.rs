fn main() {
    let mut s = lab::Scenario::default();
    let args: Vec<String> = std::env::args().skip(1).collect();
    s.apply_overrides(&args).unwrap();
    let mut csv = lab::log::CsvLog::create(std::path::Path::new("/tmp/run.csv")).unwrap();
    let r = lab::run(&s, Some(&mut csv), &mut |_| {}).unwrap();
    print!("{}", lab::report::rmse_table(&s, &r.metrics));
    for l in lab::report::summary_lines(&r) { println!("{l}"); }
    println!("rtf {:.1} wall {:.2}", r.real_time_factor(), r.wall_s);
    for chunk in r.log.chunks(500) {
        let n = chunk.len() as f64;
        let mean = |g: &dyn Fn(&lab::log::LogRow) -> nalgebra::Vector3<f64>| chunk.iter().map(|x| g(x)).fold(nalgebra::Vector3::zeros(), |a, b| a + b) / n;
        let f = mean(&|x| x.f);
        let tf = mean(&|x| x.true_f);
        let ep = mean(&|x| x.s_p - x.p);
        let dpo = mean(&|x| x.p_o - x.p);
        let fsd = (chunk.iter().map(|x| (x.f - f).norm_squared()).sum::<f64>() / n).sqrt();
        let tsd = (chunk.iter().map(|x| (x.true_f - tf).norm_squared()).sum::<f64>() / n).sqrt();
        let c = chunk.iter().filter(|x| x.contact).count();
        let e = chunk.iter().filter(|x| x.expected_contact).count();
        println!("{:5.1} f {:6.2} {:6.2} {:6.2} sd {:5.2} | true {:6.2} {:6.2} {:6.2} sd {:5.2} | Sp-p {:6.1} {:6.1} | po-p {:5.1} {:5.1} | c {c:3} e {e:3}", chunk[0].time_s, f.x, f.y, f.z, fsd, tf.x, tf.y, tf.z, tsd, ep.x, ep.z, dpo.x, dpo.z);
    }
}
