use mps_model::formats::graph::GraphFile;
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let (_, g) = GraphFile::load(std::path::Path::new(&a[0])).unwrap();
    let (_, e) = GraphFile::load(std::path::Path::new(&a[1])).unwrap();
    let (mut hit, mut tot) = (0, 0);
    for i in 0..e.vertices.len() {
        let (te, _) = e.successors(i);
        let (tg, _) = g.successors(i);
        for t in te {
            tot += 1;
            if tg.contains(t) {
                hit += 1;
            }
        }
    }
    println!("recall {hit}/{tot} = {:.4}", hit as f64 / tot as f64);
}
