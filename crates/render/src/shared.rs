//! One truth for the structs Rust and WGSL share: each `#[repr(C)]` Rust twin declares its
//! WGSL name and every field with its offset (`shared_struct!`), and a unit test holds the
//! declaration against naga's layout of the WGSL struct of that name, field by field (name and
//! offset) and in size. Two fields swapped on either side fail it, even where the size agrees.

/// A Rust struct shared with WGSL, as declared by `shared_struct!`.
#[derive(Clone, Copy, Debug)]
pub struct SharedStruct {
    /// The WGSL struct's name.
    pub wgsl: &'static str,
    /// The Rust struct's size in bytes (`size_of`), which WGSL's must equal.
    pub size: usize,
    /// (field name, byte offset), in declaration order; names as in WGSL.
    pub fields: &'static [(&'static str, usize)],
}

/// Declares a Rust struct's WGSL twin: `shared_struct!(ViewUniform as "View" { view_proj,
/// inv_view_proj, … })`. Every field must be listed, named as in WGSL.
macro_rules! shared_struct {
    ($ty:ty as $wgsl:literal { $($field:ident),* $(,)? }) => {
        $crate::shared::SharedStruct {
            wgsl: $wgsl,
            size: ::std::mem::size_of::<$ty>(),
            fields: &[$((stringify!($field), ::std::mem::offset_of!($ty, $field))),*],
        }
    };
}
pub(crate) use shared_struct;

/// Checks `twin` against the WGSL struct of its name in `module`: Ok(false) when the module
/// has no such struct, Ok(true) when every field matches in name and offset and the sizes
/// agree, an error naming the first difference otherwise.
#[cfg(test)]
pub fn check(module: &naga::Module, twin: &SharedStruct) -> Result<bool, String> {
    let mut layouter = naga::proc::Layouter::default();
    layouter
        .update(module.to_ctx())
        .map_err(|e| format!("layout: {e}"))?;
    for (h, ty) in module.types.iter() {
        if ty.name.as_deref() != Some(twin.wgsl) {
            continue;
        }
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            return Err(format!("{} is not a struct in WGSL", twin.wgsl));
        };
        let size = layouter[h].size as usize;
        if size != twin.size || *span as usize != twin.size {
            return Err(format!(
                "struct {}: {} bytes in WGSL, {} in Rust",
                twin.wgsl, size, twin.size
            ));
        }
        let wgsl: Vec<(String, usize)> = members
            .iter()
            .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
            .collect();
        for (k, (name, offset)) in twin.fields.iter().enumerate() {
            match wgsl.get(k) {
                Some((n, o)) if n == name && o == offset => {}
                Some((n, o)) => {
                    return Err(format!(
                        "struct {}: field {k} is `{n}` at byte {o} in WGSL, `{name}` at byte {offset} in Rust",
                        twin.wgsl
                    ));
                }
                None => {
                    return Err(format!(
                        "struct {}: Rust field `{name}` has no WGSL twin",
                        twin.wgsl
                    ));
                }
            }
        }
        if wgsl.len() != twin.fields.len() {
            return Err(format!(
                "struct {}: {} fields in WGSL, {} declared in Rust",
                twin.wgsl,
                wgsl.len(),
                twin.fields.len()
            ));
        }
        return Ok(true);
    }
    Ok(false)
}
