use mps_model::formats::graph::GraphFile;
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let (_, g) = GraphFile::load(std::path::Path::new(&a[0])).unwrap();
    let clip: usize = g.clips.iter().position(|c| c.name == a[1]).unwrap();
    let name = |v: u32| {
        let x = g.vertices[v as usize];
        format!("{}[{}..{}]", g.clips[x.clip as usize].name.replace("dataset-", ""), x.start, x.end)
    };
    for i in 0..g.vertices.len() {
        let (t, w) = g.successors(i);
        let from_clip = g.vertices[i].clip as usize == clip;
        for (t, w) in t.iter().zip(w) {
            let to_clip = g.vertices[*t as usize].clip as usize == clip;
            if from_clip != to_clip && (from_clip || to_clip) {
                println!("{} -> {} {:.4}", name(i as u32), name(*t), w);
            }
        }
    }
}
