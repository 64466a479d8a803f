//! Per-face part labels of an object mesh (handle, blade, lid, ...), used by the contact
//! summary. A mesh without labels is one part named [`PartLabels::WHOLE_OBJECT`].

use crate::error::GeomError;
use serde::{Deserialize, Serialize};

/// One part index per face plus the part names.
///
/// Invariant (checked by [`PartLabels::try_new`]): `face_part.len()` equals the mesh's face
/// count and every entry indexes `names`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartLabels {
    /// Part names, indexed by the values of `face_part`.
    pub names: Vec<String>,
    /// Part index of each face, in face order.
    pub face_part: Vec<u16>,
}

impl PartLabels {
    /// The name of the single part of an unlabelled mesh.
    pub const WHOLE_OBJECT: &'static str = "object";

    /// Checks lengths and indices against a mesh with `num_faces` faces.
    pub fn try_new(
        names: Vec<String>,
        face_part: Vec<u16>,
        num_faces: usize,
    ) -> Result<Self, GeomError> {
        if face_part.len() != num_faces {
            return Err(GeomError::InvalidArgument {
                what: "part labels".into(),
                reason: format!(
                    "{} labels for {num_faces} faces; expected one label per face",
                    face_part.len()
                ),
            });
        }
        if let Some((face, &p)) = face_part
            .iter()
            .enumerate()
            .find(|(_, p)| **p as usize >= names.len())
        {
            return Err(GeomError::InvalidArgument {
                what: "part labels".into(),
                reason: format!(
                    "face {face} has part {p}, but only {} part names are given",
                    names.len()
                ),
            });
        }
        Ok(PartLabels { names, face_part })
    }

    /// All faces in one part named `"object"`.
    pub fn whole_object(num_faces: usize) -> Self {
        PartLabels {
            names: vec![Self::WHOLE_OBJECT.into()],
            face_part: vec![0; num_faces],
        }
    }

    /// Name of the part of face `face`.
    pub fn part_name_of_face(&self, face: usize) -> &str {
        &self.names[self.face_part[face] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrong_length_and_unknown_part_are_refused() {
        let e = PartLabels::try_new(vec!["a".into()], vec![0, 0], 3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("2 labels for 3 faces"), "{e}");
        let e = PartLabels::try_new(vec!["a".into()], vec![0, 1], 2)
            .unwrap_err()
            .to_string();
        assert!(e.contains("face 1 has part 1"), "{e}");
        let ok = PartLabels::try_new(vec!["a".into(), "b".into()], vec![0, 1], 2).unwrap();
        assert_eq!(ok.part_name_of_face(1), "b");
    }
}
