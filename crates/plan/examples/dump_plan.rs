//! Prints a plan step by step with the graph's view of each transition (a debugging aid).
//! `cargo run -p mps-plan --example dump_plan PLAN GRAPH`
use mps_model::formats::{graph::GraphFile, plan::PlanFile};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (_, p) = PlanFile::load(a[1].as_ref()).expect("plan");
    let (_, g) = GraphFile::load(a[2].as_ref()).expect("graph");
    let pg = mps_plan::view::PlanGraph::new(&g);
    let mut prev: Option<usize> = None;
    for s in &p.steps {
        let v = g.vertices[s.vertex as usize];
        let natural = prev.map(|i| g.natural[i] == s.vertex).unwrap_or(false);
        let best = prev.map(|i| pg.successors(i).map(|(_, c)| c).fold(f64::INFINITY, f64::min)).unwrap_or(0.0);
        println!(
            "v{:4} clip {} frames {:4}..{:4} s {:6.2} adv {:.3} trans {:.3} (best {:.3}{}) fit {:.3}",
            s.vertex,
            g.clips[v.clip as usize].name,
            v.start,
            v.end,
            s.s_m,
            pg.advance_m[s.vertex as usize],
            s.cost_transition,
            best,
            if natural { ", natural" } else { "" },
            s.cost_fitness
        );
        prev = Some(s.vertex as usize);
    }
    if let Some(i) = prev {
        let succ: Vec<String> = pg.successors(i).take(8).map(|(t, c)| format!("{t}:{c:.2}")).collect();
        println!("successors of v{i}: {}", succ.join(" "));
    }
}
