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
        let offset = self.align();
        self.bin.extend_from_slice(bytes);
        self.view_of(root, offset, target)
    }

    /// Pads the buffer to a multiple of four bytes (every view's alignment); returns its
    /// length, where the next view starts.
    fn align(&mut self) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.bin.len()
    }

    /// A view of the bytes from `offset` to the buffer's end.
    fn view_of(
        &mut self,
        root: &mut Root,
        offset: usize,
        target: Option<Target>,
    ) -> Index<json::buffer::View> {
        root.push(json::buffer::View {
            buffer: Index::new(0),
            byte_length: USize64::from(self.bin.len() - offset),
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
        // Straight into the binary buffer, four bytes a component, no staging copy.
        let offset = self.align();
        self.bin.resize(offset + data.len() * N * 4, 0);
        if let Some(out) = self.bin.get_mut(offset..) {
            for (slot, x) in out.chunks_exact_mut(4).zip(data.iter().flatten()) {
                slot.copy_from_slice(&x.to_le_bytes());
            }
        }
        let mut lo = [f32::INFINITY; N];
        let mut hi = [f32::NEG_INFINITY; N];
        if with_bounds {
            for e in data {
                for (k, &x) in e.iter().enumerate() {
                    lo[k] = lo[k].min(x);
                    hi[k] = hi[k].max(x);
                }
            }
        }
        let view = self.view_of(root, offset, target);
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
        let (bytes, component) = narrowest(
            data.iter().flatten().copied(),
            |j| j <= u16::from(u8::MAX),
            |j| [j as u8],
            u16::to_le_bytes,
            [ComponentType::U8, ComponentType::U16],
        );
        let view = self.view(root, &bytes, Some(Target::ArrayBuffer));
        Self::accessor(root, view, data.len(), component, Type::Vec4, None, false)
    }

    /// A `SCALAR` index accessor: unsigned short when every index is below 65535 (which is
    /// the primitive-restart value and may not appear), else unsigned int.
    pub fn index_accessor(&mut self, root: &mut Root, indices: &[u32]) -> Index<json::Accessor> {
        let (bytes, component) = narrowest(
            indices.iter().copied(),
            |i| i < u32::from(u16::MAX),
            |i| (i as u16).to_le_bytes(),
            u32::to_le_bytes,
            [ComponentType::U16, ComponentType::U32],
        );
        let view = self.view(root, &bytes, Some(Target::ElementArrayBuffer));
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

/// `values` as little-endian bytes in the smaller of the two component types glTF allows
/// for them (`types[0]`, written by `small`) when every value `fits` it, else in the larger
/// (`types[1]`, written by `large`): the bytes and the type chosen.
fn narrowest<T: Copy, const S: usize, const L: usize>(
    values: impl Iterator<Item = T> + Clone,
    fits: impl Fn(T) -> bool,
    small: impl Fn(T) -> [u8; S],
    large: impl Fn(T) -> [u8; L],
    types: [ComponentType; 2],
) -> (Vec<u8>, ComponentType) {
    if values.clone().all(fits) {
        (values.flat_map(small).collect(), types[0])
    } else {
        (values.flat_map(large).collect(), types[1])
    }
}

#[cfg(test)]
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

    /// The component types of the accessors of `root`, in order.
    fn component_types(root: &Root) -> Vec<ComponentType> {
        root.accessors
            .iter()
            .map(|a| match a.component_type {
                Checked::Valid(GenericComponentType(c)) => c,
                Checked::Invalid => panic!("invalid"),
            })
            .collect()
    }

    #[test]
    fn joint_index_type_follows_the_largest_index() {
        let mut root = Root::default();
        let mut b = BufferBuilder::default();
        b.joints_accessor(&mut root, &[[0, 1, 255, 0]]);
        b.joints_accessor(&mut root, &[[0, 1, 256, 0]]);
        let want = [ComponentType::U8, ComponentType::U16];
        assert_eq!(component_types(&root), want);
    }

    #[test]
    fn index_type_avoids_the_restart_value() {
        let mut root = Root::default();
        let mut b = BufferBuilder::default();
        b.index_accessor(&mut root, &[0, 65534]);
        b.index_accessor(&mut root, &[0, 65535]);
        let want = [ComponentType::U16, ComponentType::U32];
        assert_eq!(component_types(&root), want);
    }

    #[test]
    fn narrowed_values_are_little_endian() {
        let types = [ComponentType::U16, ComponentType::U32];
        let narrow = |v: &[u32]| {
            narrowest(
                v.iter().copied(),
                |i| i < 0x1_0000,
                |i| (i as u16).to_le_bytes(),
                u32::to_le_bytes,
                types,
            )
        };
        assert_eq!(narrow(&[1, 0x0203]), (vec![1, 0, 3, 2], ComponentType::U16));
        assert_eq!(
            narrow(&[1, 0x1_0203]),
            (vec![1, 0, 0, 0, 3, 2, 1, 0], ComponentType::U32)
        );
    }
}
