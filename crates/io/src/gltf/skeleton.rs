//! Finding the skeleton in a glTF node graph.
//!
//! The joints are a skin's joints when the file has a skin the animation drives (the
//! first such skin with the most animated joints); otherwise the node tree under the
//! animated nodes' lowest common ancestor. In both cases the joints are listed depth
//! first from the root, children in the file's order, so that every parent comes before
//! its children. Nodes marked as BVH end sites become their parent's end site; nodes that
//! hold a mesh or a camera and are not animated are left out.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use super::EXTRAS_END_SITE;
use gltf_json as json;
use std::collections::HashSet;

/// The joints of the skeleton, as node indices.
pub(super) struct Rig {
    /// Node of each joint, parents first; joint 0 is the root.
    pub nodes: Vec<usize>,
    /// Parent joint of each joint.
    pub parents: Vec<Option<usize>>,
    /// The end-site node below each joint, if it has one.
    pub end_sites: Vec<Option<usize>>,
    /// The nodes above the root, from the top down.
    pub ancestors: Vec<usize>,
}

/// The parent of every node, checking that no node has two parents and that the graph
/// has no cycle.
pub(super) fn parents(root: &json::Root) -> Result<Vec<Option<usize>>, String> {
    let mut parent = vec![None; root.nodes.len()];
    for (i, node) in root.nodes.iter().enumerate() {
        for child in node.children.iter().flatten() {
            let c = child.value();
            match parent.get_mut(c) {
                None => return Err(format!("node {i} has a child {c} that does not exist")),
                Some(Some(p)) => return Err(format!("node {c} is a child of both node {p} and node {i}")),
                Some(slot) => *slot = Some(i),
            }
        }
    }
    // With at most one parent per node, a node is on (or below) a cycle exactly when it
    // cannot be reached from a node without a parent.
    let mut reached = vec![false; parent.len()];
    let mut stack: Vec<usize> = parent.iter().enumerate().filter(|(_, p)| p.is_none()).map(|(n, _)| n).collect();
    while let Some(n) = stack.pop() {
        if let Some(r) = reached.get_mut(n) {
            *r = true;
        }
        stack.extend(children(root, n));
    }
    if let Some(n) = reached.iter().position(|r| !r) {
        return Err(format!("the node hierarchy has a cycle through node {n}"));
    }
    Ok(parent)
}

/// The children of node `n` (none for a node that does not exist).
fn children(root: &json::Root, n: usize) -> impl Iterator<Item = usize> + '_ {
    root.nodes.get(n).into_iter().flat_map(|node| node.children.iter().flatten().map(|c| c.value()))
}

/// Node `n` and its ancestors, from `n` up to the top (the hierarchy has no cycle:
/// [`parents`] checked).
fn chain(parent: &[Option<usize>], n: usize) -> Vec<usize> {
    let mut out = vec![n];
    while let Some(p) = out.last().and_then(|&m| parent.get(m).copied().flatten()) {
        out.push(p);
    }
    out
}

/// The lowest common ancestor of `nodes` (all in one tree), or `None` if they are in
/// different trees. The ancestors of the first node, from the top, are cut back to the
/// longest prefix that every other node's chain also starts with.
fn common_ancestor(parent: &[Option<usize>], nodes: &[usize]) -> Option<usize> {
    let first = nodes.first()?;
    let mut common: Vec<usize> = chain(parent, *first).into_iter().rev().collect();
    for &n in nodes.iter().skip(1) {
        let other: Vec<usize> = chain(parent, n).into_iter().rev().collect();
        let same = common.iter().zip(&other).take_while(|(a, b)| a == b).count();
        common.truncate(same);
    }
    common.last().copied()
}

/// True if `node` is marked as a BVH end site in its extras.
pub(super) fn is_end_site(node: &json::Node) -> bool {
    super::read::extras_value(&node.extras)
        .and_then(|v| v.get(EXTRAS_END_SITE).and_then(|b| b.as_bool()))
        .unwrap_or(false)
}

/// The skeleton driven by the animated nodes `animated` (see the module docs).
pub(super) fn find(root: &json::Root, parent: &[Option<usize>], animated: &HashSet<usize>) -> Result<Rig, String> {
    let skin = best_skin(root, animated);
    let (top, members) = match skin {
        Some(joints) => skin_members(root, parent, &joints)?,
        None => tree_members(root, parent, animated)?,
    };
    let (nodes, parents) = depth_first(root, top, &members);
    let end_sites = nodes
        .iter()
        .map(|&n| children(root, n).find(|&c| !members.contains(&c) && root.nodes.get(c).is_some_and(is_end_site)))
        .collect();
    let mut ancestors = chain(parent, top);
    ancestors.remove(0);
    ancestors.reverse();
    Ok(Rig { nodes, parents, end_sites, ancestors })
}

/// The joints of the skin with the most animated joints (the first on a tie), if any
/// skin has one.
fn best_skin(root: &json::Root, animated: &HashSet<usize>) -> Option<Vec<usize>> {
    let mut best: Option<(usize, Vec<usize>)> = None;
    for skin in &root.skins {
        let joints: Vec<usize> = skin.joints.iter().map(|j| j.value()).filter(|&j| j < root.nodes.len()).collect();
        let hits = joints.iter().filter(|j| animated.contains(j)).count();
        if hits > 0 && best.as_ref().is_none_or(|(h, _)| hits > *h) {
            best = Some((hits, joints));
        }
    }
    best.map(|(_, joints)| joints)
}

/// A skin's root and joint set: the joints' lowest common ancestor (the top-most joint
/// when there is one) and every node on the way from it down to a joint. Joints marked
/// as end sites (mps makes them skin joints too) stay end sites.
fn skin_members(
    root: &json::Root,
    parent: &[Option<usize>],
    joints: &[usize],
) -> Result<(usize, HashSet<usize>), String> {
    let joints: Vec<usize> = joints.iter().copied().filter(|&j| !root.nodes.get(j).is_some_and(is_end_site)).collect();
    let top = common_ancestor(parent, &joints).ok_or("the skin's joints are not in one node tree")?;
    let mut members = HashSet::new();
    for &j in &joints {
        for n in chain(parent, j) {
            members.insert(n);
            if n == top {
                break;
            }
        }
    }
    Ok((top, members))
}

/// Without a skin: the tree holding most animated nodes, rooted at their lowest common
/// ancestor, with everything below it except end sites and unanimated meshes or cameras.
fn tree_members(
    root: &json::Root,
    parent: &[Option<usize>],
    animated: &HashSet<usize>,
) -> Result<(usize, HashSet<usize>), String> {
    let mut by_tree: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    let mut sorted: Vec<usize> = animated.iter().copied().collect();
    sorted.sort_unstable();
    for n in sorted {
        let top = *chain(parent, n).last().unwrap_or(&n);
        by_tree.entry(top).or_default().push(n);
    }
    let group = by_tree
        .into_values()
        .max_by_key(|g| g.len())
        .ok_or("the animation animates no node's translation or rotation")?;
    let top = common_ancestor(parent, &group).ok_or("the animated nodes have no common root")?;
    let mut members = HashSet::new();
    let mut stack = vec![top];
    while let Some(n) = stack.pop() {
        let Some(node) = root.nodes.get(n) else { continue };
        let prop = node.mesh.is_some() || node.camera.is_some();
        if n != top && (is_end_site(node) || (prop && !animated.contains(&n))) {
            continue;
        }
        members.insert(n);
        stack.extend(node.children.iter().flatten().map(|c| c.value()));
    }
    Ok((top, members))
}

/// The members below `top` in depth-first order (children in file order) with each one's
/// parent joint. An explicit stack, so that a deep chain cannot overflow the call stack.
fn depth_first(root: &json::Root, top: usize, members: &HashSet<usize>) -> (Vec<usize>, Vec<Option<usize>>) {
    let mut nodes = Vec::new();
    let mut parents = Vec::new();
    let mut stack = vec![(top, None)];
    while let Some((n, p)) = stack.pop() {
        let joint = nodes.len();
        nodes.push(n);
        parents.push(p);
        let kids: Vec<usize> = children(root, n).collect();
        for &c in kids.iter().rev() {
            if members.contains(&c) {
                stack.push((c, Some(joint)));
            }
        }
    }
    (nodes, parents)
}
