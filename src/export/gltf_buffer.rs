//! The binary buffer of a glTF document and its typed accessors: every accessor gets its own
//! tightly packed buffer view, aligned to 4 bytes (glTF 2.0 §3.6.2.4: an accessor's offset is
//! a multiple of its component size, and a vertex attribute's stride a multiple of 4).
//!
//! Every float passes [`to_f32`] first, so no NaN or infinity (nor an f64 too large for f32)
//! ever reaches the file.

use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::buffer::Target;
use json::validation::{Checked, USize64};
use json::{Index, Root};

use super::ExportError;

/// `x` as f32, or [`ExportError::NonFinite`] naming `what` if it is NaN, infinite, or
/// overflows f32.
///
/// # Errors
/// [`ExportError::NonFinite`].
pub fn to_f32(x: f64, what: impl FnOnce() -> String) -> Result<f32, ExportError> {
    let y = x as f32;
    if y.is_finite() {
        Ok(y)
    } else {
        Err(ExportError::NonFinite { what: what() })
    }
}

/// Appends accessor data to one binary buffer (buffer 0 of the document).
#[derive(Debug, Default)]
pub struct BufferBuilder {
    /// The bytes written so far (little endian, as glTF requires).
    pub bin: Vec<u8>,
}

impl BufferBuilder {
    fn view(
        &mut self,
        root: &mut Root,
        bytes: &[u8],
        target: Option<Target>,
    ) -> Index<json::buffer::View> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        root.push(json::buffer::View {
            buffer: Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: Default::default(),
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn accessor(
        root: &mut Root,
        view: Index<json::buffer::View>,
        count: usize,
        component: ComponentType,
        type_: Type,
        bounds: Option<(Vec<f32>, Vec<f32>)>,
        normalized: bool,
    ) -> Index<json::Accessor> {
        let to_value = |v: Vec<f32>| {
            json::Value::from(v.into_iter().map(json::Value::from).collect::<Vec<_>>())
        };
        let (min, max) = match bounds {
            Some((lo, hi)) => (Some(to_value(lo)), Some(to_value(hi))),
            None => (None, None),
        };
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Checked::Valid(GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Checked::Valid(type_),
            min,
            max,
            name: None,
            normalized,
            sparse: None,
        })
    }

    /// A float accessor of `N` components per element (`type_` must match `N`), with
    /// per-component `min`/`max` when `with_bounds` (required on POSITION and on animation
    /// inputs).
    pub fn f32_accessor<const N: usize>(
        &mut self,
        root: &mut Root,
        data: &[[f32; N]],
        type_: Type,
        target: Option<Target>,
        with_bounds: bool,
    ) -> Index<json::Accessor> {
        let mut bytes = Vec::with_capacity(data.len() * N * 4);
        let mut lo = [f32::INFINITY; N];
        let mut hi = [f32::NEG_INFINITY; N];
        for e in data {
            for (k, &x) in e.iter().enumerate() {
                bytes.extend_from_slice(&x.to_le_bytes());
                lo[k] = lo[k].min(x);
                hi[k] = hi[k].max(x);
            }
        }
        let view = self.view(root, &bytes, target);
        let bounds = (with_bounds && !data.is_empty()).then(|| (lo.to_vec(), hi.to_vec()));
        Self::accessor(
            root,
            view,
            data.len(),
            ComponentType::F32,
            type_,
            bounds,
            false,
        )
    }

    /// A `VEC4` accessor of joint indices, unsigned byte when every index fits, else
    /// unsigned short (the two types glTF allows for `JOINTS_0`).
    pub fn joints_accessor(&mut self, root: &mut Root, data: &[[u16; 4]]) -> Index<json::Accessor> {
        let small = data.iter().flatten().all(|&j| j <= u16::from(u8::MAX));
        let mut bytes = Vec::with_capacity(data.len() * if small { 4 } else { 8 });
        for &j in data.iter().flatten() {
            if small {
                bytes.push(j as u8);
            } else {
                bytes.extend_from_slice(&j.to_le_bytes());
            }
        }
        let view = self.view(root, &bytes, Some(Target::ArrayBuffer));
        let component = if small {
            ComponentType::U8
        } else {
            ComponentType::U16
        };
        Self::accessor(root, view, data.len(), component, Type::Vec4, None, false)
    }

    // Same shape as the joint accessor above, with other component types (u16/u32 here,
    // u8/u16 there) and another buffer target: glTF fixes each pair.
    /// A `SCALAR` index accessor: unsigned short when every index is below 65535 (which is
    /// the primitive-restart value and may not appear), else unsigned int.
    pub fn index_accessor(&mut self, root: &mut Root, indices: &[u32]) -> Index<json::Accessor> {
        let small = indices.iter().all(|&i| i < u32::from(u16::MAX));
        let mut bytes = Vec::with_capacity(indices.len() * if small { 2 } else { 4 });
        for &i in indices {
            if small {
                bytes.extend_from_slice(&(i as u16).to_le_bytes());
            } else {
                bytes.extend_from_slice(&i.to_le_bytes());
            }
        }
        let view = self.view(root, &bytes, Some(Target::ElementArrayBuffer));
        let component = if small {
            ComponentType::U16
        } else {
            ComponentType::U32
        };
        Self::accessor(
            root,
            view,
            indices.len(),
            component,
            Type::Scalar,
            None,
            false,
        )
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn rejects_nan_infinity_and_f32_overflow() {
        assert!(to_f32(f64::NAN, || "x".into()).is_err());
        assert!(to_f32(f64::INFINITY, || "x".into()).is_err());
        assert!(to_f32(1e300, || "x".into()).is_err());
        assert_eq!(to_f32(0.5, || "x".into()).unwrap(), 0.5);
    }

    #[test]
    fn views_are_aligned_and_bounds_exact() {
        let mut root = Root::default();
        let mut b = BufferBuilder::default();
        b.index_accessor(&mut root, &[0, 1, 2]);
        let a = b.f32_accessor(
            &mut root,
            &[[1.0f32, -2.0, 3.0], [0.5, 4.0, -1.0]],
            Type::Vec3,
            None,
            true,
        );
        let view = &root.buffer_views[1];
        assert_eq!(view.byte_offset.unwrap().0 % 4, 0);
        let acc = &root.accessors[a.value()];
        assert_eq!(
            acc.min.as_ref().unwrap(),
            &serde_json::json!([0.5, -2.0, -1.0])
        );
        assert_eq!(
            acc.max.as_ref().unwrap(),
            &serde_json::json!([1.0, 4.0, 3.0])
        );
    }

    #[test]
    fn joint_index_type_follows_the_largest_index() {
        let mut root = Root::default();
        let mut b = BufferBuilder::default();
        b.joints_accessor(&mut root, &[[0, 1, 255, 0]]);
        b.joints_accessor(&mut root, &[[0, 1, 256, 0]]);
        let ct = |i: usize| match root.accessors[i].component_type {
            Checked::Valid(GenericComponentType(c)) => c,
            Checked::Invalid => panic!("invalid"),
        };
        assert_eq!(ct(0), ComponentType::U8);
        assert_eq!(ct(1), ComponentType::U16);
    }
}
