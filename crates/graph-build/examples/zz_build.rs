use mps_model::formats::library::LibraryFile;
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let t = std::time::Instant::now();
    let (h, lib) = LibraryFile::load(std::path::Path::new(&a[0])).unwrap();
    let load = t.elapsed().as_secs_f64();
    let mut cfg = mps_graph_build::Config::default();
    if a.get(2).map(|s| s == "exact").unwrap_or(false) {
        cfg.search = mps_graph_build::Search::Exact;
    }
    let b = mps_graph_build::build(lib, &h.fingerprint, &cfg, &mps_model::progress::Silent).unwrap();
    let build = t.elapsed().as_secs_f64() - load;
    b.graph.save(std::path::Path::new(&a[1]), &b.fingerprint).unwrap();
    let s = mps_graph_build::GraphStats::of(&b.graph);
    println!(
        "load {load:.2} s, build {build:.2} s, total {:.2} s; {} vertices {} edges kept {:.3}",
        t.elapsed().as_secs_f64(),
        s.vertices,
        s.edges,
        s.scc_kept_fraction
    );
}
