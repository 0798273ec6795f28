//! Every RON example in docs/FORMAT.md is accepted by the loader: the documentation cannot
//! drift from the format. Fragments (keys, animate blocks) are placed in a minimal file.

use std::path::Path;

use lensing::sequence::{Overrides, Sequence};

fn ron_blocks(markdown: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in markdown.lines() {
        match (&mut current, line.trim_start()) {
            (None, "```ron") => current = Some(String::new()),
            (Some(block), "```") => {
                blocks.push(std::mem::take(block));
                current = None;
            }
            (Some(block), _) => {
                block.push_str(line);
                block.push('\n');
            }
            _ => {}
        }
    }
    blocks
}

/// A whole file around a fragment of one.
fn whole_file(block: &str) -> String {
    let block = block.trim().trim_end_matches(',');
    let outputs = "outputs: [Png(path: \"x.png\")]";
    if block.starts_with('(') {
        block.to_string()
    } else if block.starts_with("keys:") {
        format!("(frames: 40, camera: ({block}), {outputs})")
    } else if block.starts_with("animate:") {
        format!("(frames: 60, scene: (disk: (), dust: ()), {block}, {outputs})")
    } else {
        panic!("a RON block of an unknown kind:\n{block}");
    }
}

#[test]
fn every_ron_example_in_the_format_docs_loads() {
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/FORMAT.md"))
        .unwrap();
    let blocks = ron_blocks(&doc);
    assert!(blocks.len() >= 3, "found {} RON blocks", blocks.len());
    for block in blocks {
        let text = whole_file(&block);
        if let Err(e) = Sequence::from_ron(&text, Path::new("FORMAT.md"), &Overrides::default()) {
            panic!("{e}\nin:\n{text}");
        }
    }
}
