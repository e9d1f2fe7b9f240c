//! Prints the spread of a graph's transition costs: natural successors against the rest
//! (a debugging aid for choosing similarity scales). `cargo run -p mps-plan --example edge_costs GRAPH`
use mps_model::formats::graph::GraphFile;
fn quantiles(mut v: Vec<f64>) -> String {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p) as usize];
    format!("n {} min {:.2} p10 {:.2} p50 {:.2} p90 {:.2} max {:.2}", v.len(), q(0.0), q(0.1), q(0.5), q(0.9), q(1.0))
}
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (_, g) = GraphFile::load(a[1].as_ref()).expect("graph");
    let pg = mps_plan::view::PlanGraph::new(&g);
    let (mut natural, mut other, mut spread) = (Vec::new(), Vec::new(), Vec::new());
    for v in 0..pg.len() {
        let costs: Vec<(usize, f64)> = pg.successors(v).collect();
        for &(t, c) in &costs {
            if g.natural[v] == t as u32 {
                natural.push(c)
            } else {
                other.push(c)
            }
        }
        let others: Vec<f64> = costs.iter().filter(|(t, _)| g.natural[v] != *t as u32).map(|c| c.1).collect();
        if others.len() > 1 {
            let lo = others.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = others.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            spread.push(hi - lo);
        }
    }
    println!("natural   {}", quantiles(natural));
    println!("other     {}", quantiles(other));
    println!("row spread of other costs {}", quantiles(spread));
    println!("advance   {}", quantiles(pg.advance_m.clone()));
}
