//! The bind pose of a glTF file's skins, from their `inverseBindMatrices`: the rest the
//! skeleton is read at. Blender and three.js rest a skinned skeleton where its inverse bind
//! matrices put it, whatever pose its nodes' TRS hold (`kinema run --pose` writes the pose
//! there), so reading the nodes' TRS as the rest would turn a posed file's pose into its
//! rest. The node TRS stay the state the file shows, which the reader keeps as a pose.

use glam::{DMat4, DVec4};

use super::gltf_read::Trs;

/// Largest departure of an inverse bind matrix's bottom row from `(0, 0, 0, 1)`, and of a
/// rest local's matrix from its translation-rotation-scale, still read as affine TRS.
const AFFINE_TOLERANCE: f64 = 1e-5;

/// Smallest absolute determinant of an inverse bind matrix read as invertible.
const MIN_DETERMINANT: f64 = 1e-12;

/// Largest departure, relative to the matrix's size, of a joint's bind world matrix from its
/// node world matrix still read as the same: a file at its bind pose, whose f32 world-space
/// bind matrices lose the precision of the node TRS (a 5,000-joint chain drifts 1e-4 m
/// local by local), keeps the exact node TRS. Ten micrometres per metre is no pose.
const SAME_AS_NODES: f64 = 1e-5;

/// One skin's joints (node indices) and, when it has them, its inverse bind matrices (one
/// per joint, column-major, as the accessor holds them) with their JSON path.
pub(super) struct SkinBinds<'a> {
    pub(super) name: String,
    pub(super) joints: &'a [usize],
    pub(super) matrices: Option<(Vec<f64>, String)>,
}

/// The rest local of every node: each skinned joint's from its skin's inverse bind matrix
/// (`inverse(parent's bind world) * inverse(IBM)`), every other node's own TRS (nodes below
/// a joint then follow its bind; a joint whose bind is its node world matrix within
/// [`SAME_AS_NODES`] keeps its exact node TRS). A skin whose matrices are missing, too few, not finite,
/// not invertible or not affine, or whose bind is not a translation-rotation-scale under its
/// parent, keeps its joints' node TRS, and a note says why. A joint in several skins takes
/// its first skin's bind, and a note names each later skin that binds it elsewhere.
/// `order` lists parents before children.
pub(super) fn bind_rest(
    nodes: &[Trs],
    parent: &[Option<usize>],
    order: &[usize],
    skins: &[SkinBinds<'_>],
    notes: &mut Vec<String>,
) -> Vec<Trs> {
    let mut node_world = vec![DMat4::IDENTITY; nodes.len()];
    for &i in order {
        let above = parent[i].map_or(DMat4::IDENTITY, |p| node_world[p]);
        node_world[i] = above * nodes[i].matrix();
    }
    let mut bind_world = bind_worlds(skins, &node_world, notes);
    let mut rest = nodes.to_vec();
    let mut world = vec![DMat4::IDENTITY; nodes.len()];
    // Skins whose bind cannot be read as TRS locals fall back whole, then the tree is
    // walked again, so no skin mixes bind and node locals.
    loop {
        let mut failed = None;
        for &i in order {
            let above = parent[i].map_or(DMat4::IDENTITY, |p| world[p]);
            match bind_world[i] {
                Some(w) => match trs_of(&(above.inverse() * w)) {
                    Some(local) => {
                        rest[i] = local;
                        world[i] = above * local.matrix();
                    }
                    None => {
                        failed = Some(i);
                        break;
                    }
                },
                None => {
                    rest[i] = nodes[i];
                    world[i] = above * nodes[i].matrix();
                }
            }
        }
        let Some(i) = failed else { break };
        for skin in skins.iter().filter(|s| s.joints.contains(&i)) {
            if let Some((_, path)) = &skin.matrices {
                notes.push(fallback_note(
                    &skin.name,
                    path,
                    &format!(
                        "the bind of node {i} is not a translation, rotation and scale under its parent (shear)"
                    ),
                ));
            }
            for &j in skin.joints {
                bind_world[j] = None;
            }
        }
        bind_world[i] = None;
    }
    rest
}

/// Each node's bind world matrix from the first skin that binds it (`None`: not bound, or
/// bound where its node TRS already put it, [`same`]); a skin whose matrices cannot be read
/// binds nothing and gets a note, as does a later skin that binds a joint elsewhere.
fn bind_worlds(
    skins: &[SkinBinds<'_>],
    node_world: &[DMat4],
    notes: &mut Vec<String>,
) -> Vec<Option<DMat4>> {
    let mut bind_world: Vec<Option<DMat4>> = vec![None; node_world.len()];
    // Per node, the first skin that bound it and that bind.
    let mut bound: Vec<Option<(usize, DMat4)>> = vec![None; node_world.len()];
    for (k, skin) in skins.iter().enumerate() {
        let Some((values, path)) = &skin.matrices else {
            continue;
        };
        match skin_worlds(values, skin.joints.len()) {
            Ok(worlds) => {
                let mut conflicts: Vec<(usize, usize)> = Vec::new();
                for (&j, w) in skin.joints.iter().zip(worlds) {
                    match bound[j] {
                        None => {
                            bound[j] = Some((k, w));
                            if !same(&w, &node_world[j]) {
                                bind_world[j] = Some(w);
                            }
                        }
                        Some((first, w0)) if !same(&w, &w0) => conflicts.push((first, j)),
                        Some(_) => {}
                    }
                }
                if let Some(&(first, j)) = conflicts.first() {
                    notes.push(conflict_note(skin, &skins[first].name, j, conflicts.len()));
                }
            }
            Err(why) => notes.push(fallback_note(&skin.name, path, &why)),
        }
    }
    bind_world
}

/// The note that `skin` binds `count` joints (the first: node `node`) at another pose than
/// the skin `first` that bound them before: a skeleton has one rest, so they rest at the
/// first skin's bind and this skin's mesh was bound elsewhere (glTF lets skins share joints
/// with different inverse bind matrices; the reader cannot keep both).
fn conflict_note(skin: &SkinBinds<'_>, first: &str, node: usize, count: usize) -> String {
    let path = skin.matrices.as_ref().map_or("", |(_, p)| p.as_str());
    format!(
        "skin `{}`: {path} binds {count} joint(s) (the first: node {node}) at another pose than \
         skin `{first}`, which binds them too: they rest at `{first}`'s bind",
        skin.name
    )
}

/// The note that skin `name` keeps its node TRS as rest, and why.
fn fallback_note(name: &str, path: &str, why: &str) -> String {
    format!(
        "skin `{name}`: {path} {why}: its joints rest at their node TRS instead of the bind pose"
    )
}

/// The bind world matrices of a skin with `joints` joints, the inverses of its `values`
/// (16 per matrix, column-major), each checked finite, affine and invertible.
fn skin_worlds(values: &[f64], joints: usize) -> Result<Vec<DMat4>, String> {
    let have = values.len() / 16;
    if have < joints {
        return Err(format!(
            "holds {have} matrices for {joints} joints (one per joint is needed)"
        ));
    }
    (0..joints)
        .map(|k| {
            let mut cols = [0.0; 16];
            cols.copy_from_slice(&values[16 * k..16 * k + 16]);
            let m = DMat4::from_cols_array(&cols);
            if !m.is_finite() {
                return Err(format!("matrix {k} is not finite"));
            }
            if (m.row(3) - DVec4::W).abs().max_element() > AFFINE_TOLERANCE {
                return Err(format!(
                    "matrix {k} is not affine (its last row is not 0 0 0 1)"
                ));
            }
            if m.determinant().abs() < MIN_DETERMINANT {
                return Err(format!("matrix {k} is not invertible"));
            }
            let w = m.inverse();
            if w.is_finite() {
                Ok(w)
            } else {
                Err(format!("matrix {k} is not invertible"))
            }
        })
        .collect()
}

/// Whether bind world matrix `bind` is node world matrix `node` within [`SAME_AS_NODES`].
fn same(bind: &DMat4, node: &DMat4) -> bool {
    let size = 1.0
        + node
            .abs()
            .to_cols_array()
            .iter()
            .fold(0.0f64, |a, b| a.max(*b));
    (0..4).all(|c| (bind.col(c) - node.col(c)).abs().max_element() <= SAME_AS_NODES * size)
}

/// `m` as translation, rotation and scale when it is one (within [`AFFINE_TOLERANCE`] of
/// the matrix they make, relative to its size).
fn trs_of(m: &DMat4) -> Option<Trs> {
    let (s, r, t) = m.to_scale_rotation_translation();
    if !(s.is_finite() && r.is_finite() && t.is_finite()) || s.abs().min_element() < 1e-12 {
        return None;
    }
    let trs = Trs {
        t,
        r: r.normalize(),
        s,
    };
    let size = 1.0
        + m.abs()
            .to_cols_array()
            .iter()
            .fold(0.0f64, |a, b| a.max(*b));
    let back = trs.matrix();
    let off = (0..4)
        .map(|c| (back.col(c) - m.col(c)).abs().max_element())
        .fold(0.0, f64::max);
    (off <= AFFINE_TOLERANCE * size).then_some(trs)
}

/// Whether two rest locals differ by more than reading noise (a micrometre, a microradian,
/// a millionth of scale).
pub(super) fn differs(a: &Trs, b: &Trs) -> bool {
    (a.t - b.t).length() > 1e-6 * (1.0 + b.t.length())
        || a.r.dot(b.r).abs() < 1.0 - 1e-12
        || (a.s - b.s).abs().max_element() > 1e-6
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DQuat, DVec3};

    fn trs(t: DVec3, r: DQuat) -> Trs {
        Trs {
            t,
            r,
            s: DVec3::ONE,
        }
    }

    fn ibm_values(worlds: &[DMat4]) -> Vec<f64> {
        worlds
            .iter()
            .flat_map(|w| w.inverse().to_cols_array())
            .collect()
    }

    /// A chain armature(0) -> a(1) -> b(2) -> tip(3, no joint), posed by its node TRS.
    fn posed_chain() -> (Vec<Trs>, Vec<Option<usize>>, Vec<usize>) {
        let nodes = vec![
            trs(DVec3::new(0.0, 0.0, 1.0), DQuat::IDENTITY),
            trs(DVec3::new(0.0, 1.0, 0.0), DQuat::from_rotation_z(0.7)),
            trs(DVec3::new(0.0, 0.5, 0.0), DQuat::from_rotation_x(-1.1)),
            trs(DVec3::new(0.0, 0.25, 0.0), DQuat::IDENTITY),
        ];
        (
            nodes,
            vec![None, Some(0), Some(1), Some(2)],
            vec![0, 1, 2, 3],
        )
    }

    #[test]
    fn joints_rest_at_the_inverse_of_their_bind_matrices() {
        let (nodes, parent, order) = posed_chain();
        // Bound straight up: a at (0,1,1), b at (0,1.5,1), both unrotated.
        let a = DMat4::from_translation(DVec3::new(0.0, 1.0, 1.0));
        let b = DMat4::from_translation(DVec3::new(0.0, 1.5, 1.0));
        let joints = [1, 2];
        let skins = [SkinBinds {
            name: "s".into(),
            joints: &joints,
            matrices: Some((ibm_values(&[a, b]), "accessors[0]".into())),
        }];
        let mut notes = Vec::new();
        let rest = bind_rest(&nodes, &parent, &order, &skins, &mut notes);
        assert!(notes.is_empty(), "{notes:?}");
        assert!((rest[1].t - DVec3::new(0.0, 1.0, 0.0)).length() < 1e-12);
        assert!(rest[1].r.angle_between(DQuat::IDENTITY) < 1e-9);
        assert!((rest[2].t - DVec3::new(0.0, 0.5, 0.0)).length() < 1e-12);
        assert!(rest[2].r.angle_between(DQuat::IDENTITY) < 1e-9);
        // The armature and the tip (not joints) keep their node TRS.
        assert!(!differs(&rest[0], &nodes[0]));
        assert!(!differs(&rest[3], &nodes[3]));
        assert!(differs(&rest[1], &nodes[1]));
    }

    #[test]
    fn bad_matrices_fall_back_to_the_node_trs_with_a_note() {
        let (nodes, parent, order) = posed_chain();
        let joints = [1, 2];
        let good = ibm_values(&[DMat4::IDENTITY, DMat4::IDENTITY]);
        let mut singular = good.clone();
        singular[20..24].fill(0.0); // matrix 1 flattens y
        let mut projective = good.clone();
        projective[3] = 0.5;
        let mut infinite = good.clone();
        infinite[5] = f64::INFINITY;
        let mut sheared = good.clone();
        sheared[4] = 0.8; // column 1, row 0: x grows with y
        let cases = [
            (good[..16].to_vec(), "1 matrices for 2 joints"),
            (singular, "matrix 1 is not invertible"),
            (projective, "matrix 0 is not affine"),
            (infinite, "matrix 0 is not finite"),
            (sheared, "not a translation, rotation and scale"),
        ];
        for (values, why) in cases {
            let skins = [SkinBinds {
                name: "s".into(),
                joints: &joints,
                matrices: Some((values, "accessors[3]".into())),
            }];
            let mut notes = Vec::new();
            let rest = bind_rest(&nodes, &parent, &order, &skins, &mut notes);
            assert_eq!(notes.len(), 1, "{why}: {notes:?}");
            assert!(notes[0].contains(why), "{why}: {notes:?}");
            assert!(notes[0].contains("accessors[3]"), "{notes:?}");
            for (r, n) in rest.iter().zip(&nodes) {
                assert!(!differs(r, n), "{why}: the node TRS are kept");
            }
        }
    }

    #[test]
    fn a_bind_within_f32_noise_of_the_nodes_keeps_the_exact_node_trs() {
        let (nodes, parent, order) = posed_chain();
        let a = DMat4::from_translation(nodes[0].t) * nodes[1].matrix();
        let b = a * nodes[2].matrix();
        // Through f32, as a file holds them.
        let values: Vec<f64> = ibm_values(&[a, b])
            .iter()
            .map(|x| f64::from(*x as f32))
            .collect();
        let joints = [1, 2];
        let skins = [SkinBinds {
            name: "s".into(),
            joints: &joints,
            matrices: Some((values, "accessors[0]".into())),
        }];
        let mut notes = Vec::new();
        let rest = bind_rest(&nodes, &parent, &order, &skins, &mut notes);
        assert!(notes.is_empty(), "{notes:?}");
        for (r, n) in rest.iter().zip(&nodes) {
            assert_eq!(r.t, n.t);
            assert_eq!(r.r, n.r);
        }
    }

    #[test]
    fn a_skin_without_matrices_keeps_its_node_trs_silently() {
        let (nodes, parent, order) = posed_chain();
        let joints = [1, 2];
        let skins = [SkinBinds {
            name: "s".into(),
            joints: &joints,
            matrices: None,
        }];
        let mut notes = Vec::new();
        let rest = bind_rest(&nodes, &parent, &order, &skins, &mut notes);
        assert!(notes.is_empty());
        for (r, n) in rest.iter().zip(&nodes) {
            assert!(!differs(r, n));
        }
    }

    #[test]
    fn a_later_skin_binding_a_shared_joint_elsewhere_is_noted_and_the_first_bind_kept() {
        let (nodes, parent, order) = posed_chain();
        let a = DMat4::from_translation(DVec3::new(0.0, 1.0, 1.0));
        let b = DMat4::from_translation(DVec3::new(0.0, 1.5, 1.0));
        let b_elsewhere = DMat4::from_translation(DVec3::new(0.3, 1.5, 1.0));
        let (first, second, third) = ([1, 2], [2], [1, 2]);
        let skins = [
            SkinBinds {
                name: "body".into(),
                joints: &first,
                matrices: Some((ibm_values(&[a, b]), "accessors[0]".into())),
            },
            SkinBinds {
                name: "cloth".into(),
                joints: &second,
                matrices: Some((ibm_values(&[b_elsewhere]), "accessors[1]".into())),
            },
            // The same bind again: no conflict.
            SkinBinds {
                name: "eyes".into(),
                joints: &third,
                matrices: Some((ibm_values(&[a, b]), "accessors[2]".into())),
            },
        ];
        let mut notes = Vec::new();
        let rest = bind_rest(&nodes, &parent, &order, &skins, &mut notes);
        assert_eq!(notes.len(), 1, "{notes:?}");
        assert!(
            notes[0].starts_with("skin `cloth`: accessors[1] binds 1 joint(s) (the first: node 2)"),
            "{notes:?}"
        );
        assert!(notes[0].contains("rest at `body`'s bind"), "{notes:?}");
        assert!((rest[2].t - DVec3::new(0.0, 0.5, 0.0)).length() < 1e-12);
    }
}
