use super::*;

/// One field of a record built by hand: name, dtype, element count (`None`: scalar)
/// and its bytes.
type Column = (&'static str, &'static str, Option<usize>, Vec<u8>);

fn floats(name: &'static str, values: &[f64]) -> Column {
    let bytes = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    (name, "<f8", Some(values.len()), bytes)
}

/// The header dictionary numpy writes for `columns` and `shape`.
fn dictionary(columns: &[Column], shape: &str) -> String {
    let descr: Vec<String> = columns
        .iter()
        .map(|(name, dtype, count, _)| match count {
            None => format!("('{name}', '{dtype}')"),
            Some(count) => format!("('{name}', '{dtype}', ({count},))"),
        })
        .collect();
    format!(
        "{{'descr': [{}], 'fortran_order': False, 'shape': {shape}, }}",
        descr.join(", ")
    )
}

/// An NPY file as numpy writes it ([`crate::npy::file`]) of `dictionary` and the
/// bytes of `columns`. (For `state()` this is byte for byte the file numpy 2.4's
/// `np.save` writes.)
fn npy_with(version: u8, dictionary: &str, columns: &[Column]) -> Vec<u8> {
    let data: Vec<u8> = columns.iter().flat_map(|c| c.3.clone()).collect();
    crate::npy::file(version, dictionary, &data).unwrap()
}

fn npy(columns: &[Column]) -> Vec<u8> {
    npy_with(1, &dictionary(columns, "()"), columns)
}

/// A valid state of 4 particles on [0, 1).
fn state() -> Vec<Column> {
    vec![
        floats("x", &[0.125, 0.375, 0.625, 0.875]),
        floats("v", &[0.0, -0.5, 0.5, 1.0]),
        floats("m", &[0.25, 0.25, 0.125, 0.125]),
        floats("u", &[2.5, 2.5, 2.0, 0.0]),
    ]
}

/// Writes `bytes` to a file and reads it as the state of a tube of length 1.
fn read_bytes(bytes: &[u8]) -> Result<InitialColumns, InitialError> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("state.npy");
    std::fs::write(&path, bytes).unwrap();
    read(&path, 1.0)
}

/// The message of reading `columns`, which must fail.
fn refusal(columns: &[Column]) -> String {
    read_bytes(&npy(columns)).unwrap_err().to_string()
}

/// `state()` with `column` replaced by `values`.
fn with(column: &'static str, values: &[f64]) -> Vec<Column> {
    let mut columns = state();
    let at = columns.iter().position(|c| c.0 == column).unwrap();
    columns[at] = floats(column, values);
    columns
}

#[test]
fn reads_the_state_numpy_writes() {
    let columns = read_bytes(&npy(&state())).unwrap();
    assert_eq!(columns.position, [0.125, 0.375, 0.625, 0.875]);
    assert_eq!(columns.velocity, [0.0, -0.5, 0.5, 1.0]);
    assert_eq!(columns.mass, [0.25, 0.25, 0.125, 0.125]);
    assert_eq!(columns.specific_energy, [2.5, 2.5, 2.0, 0.0]);
    assert_eq!(columns.smoothing_length, None);
    assert_eq!(columns.viscosity_alpha, None);
    assert_eq!(columns.id, None);
    assert!(!columns.checked);
}

/// Versions 2.0 and 3.0, shape `(1,)`, optional columns, fields of every other dtype
/// in any order (skipped), a field name with a quote (Python writes `"it's"`), and a
/// header that is not padded to 64 bytes.
#[test]
fn reads_every_version_shape_and_extra_field() {
    let mut columns = vec![
        ("name", "|S5", None, b"sod\0\0".to_vec()),
        ("count", "<u8", None, 7u64.to_le_bytes().to_vec()),
        ("flags", "|u1", Some(3), vec![1, 2, 3]),
    ];
    columns.extend(state());
    columns.insert(5, floats("h", &[0.01, 0.02, 0.03, 0.04]));
    columns.push(floats("alpha", &[0.1, 1.0, 0.0, 0.5]));
    let ids: Vec<u8> = [3i64, 0, 2, 1]
        .iter()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    columns.push(("id", "<i8", Some(4), ids));
    columns.push(("ticks", "<u4", Some(2), vec![0; 8]));
    for version in [1, 2, 3] {
        for shape in ["()", "(1,)"] {
            let bytes = npy_with(version, &dictionary(&columns, shape), &columns);
            let read = read_bytes(&bytes).unwrap();
            assert_eq!(read.velocity, [0.0, -0.5, 0.5, 1.0], "{version} {shape}");
            assert_eq!(read.smoothing_length.unwrap(), [0.01, 0.02, 0.03, 0.04]);
            assert_eq!(read.viscosity_alpha.unwrap(), [0.1, 1.0, 0.0, 0.5]);
            assert_eq!(read.id.unwrap(), [3, 0, 2, 1]);
        }
    }
    let text = dictionary(&state(), "()").replace("'u'", "\"it's\"");
    let mut quoted = state();
    quoted.push(floats("u", &[1.0; 4]));
    let mut bytes = npy_with(1, &text.replace("]", ", ('u', '<f8', (4,))]"), &quoted);
    assert!(read_bytes(&bytes).is_ok());
    // Unpadded: a 16-bit length that is not the padded one.
    let plain = dictionary(&state(), "()") + "\n";
    bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((plain.len() as u16).to_le_bytes());
    bytes.extend(plain.as_bytes());
    state().iter().for_each(|c| bytes.extend(&c.3));
    assert_eq!(read_bytes(&bytes).unwrap().mass, [0.25, 0.25, 0.125, 0.125]);
}

/// A record that ends in a `crc32` field is checked against it, and the field must
/// be the one sph1d writes.
#[test]
fn a_checksum_field_is_verified() {
    let mut columns = state();
    columns.push(("crc32", "<u4", Some(3), vec![0; 12]));
    let message = refusal(&columns);
    assert!(message.contains("('crc32', '<u4', (4,))"), "{message}");
    columns.pop();
    let crc: Vec<u8> = columns
        .iter()
        .flat_map(|c| crc32fast::hash(&c.3).to_le_bytes())
        .collect();
    columns.push(("crc32", "<u4", Some(4), crc.clone()));
    assert!(read_bytes(&npy(&columns)).unwrap().checked);
    columns[2].3[0] ^= 1;
    let message = refusal(&columns);
    assert!(
        message.contains("the `m` field does not match"),
        "{message}"
    );
    assert!(
        message.contains("drop_fields") && message.contains("zlib.crc32"),
        "{message}"
    );
    columns[2].3[0] ^= 1;
    columns.push(floats("note", &[1.0]));
    let message = refusal(&columns);
    assert!(message.contains("followed by `note`"), "{message}");
}

#[test]
fn a_missing_column_is_named_with_the_fields_found() {
    let mut columns = state();
    columns.remove(2);
    let message = refusal(&columns);
    assert!(message.contains("no `m` column"), "{message}");
    assert!(
        message.contains("the fields found are x, v, u"),
        "{message}"
    );
}

/// A field of a dtype not read at all is refused by the format ([`crate::npy`]); a
/// column of a dtype read, but not a float, is refused here.
#[test]
fn a_column_of_another_dtype_is_named() {
    let mut columns = state();
    columns.insert(1, ("extra", "<f4", None, vec![0; 4]));
    let message = refusal(&columns);
    assert!(
        message.contains("field `extra` has dtype `<f4`"),
        "{message}"
    );
    let mut columns = state();
    columns[1].1 = "<u8";
    let message = refusal(&columns);
    assert!(
        message.contains("column ('v', '<u8', (4,)) must be an <f8 array"),
        "{message}"
    );
}

#[test]
fn columns_of_different_lengths_are_refused() {
    let message = refusal(&with("u", &[1.0, 1.0, 1.0]));
    assert!(
        message.contains("('u', '<f8', (3,)) must be as long as `x`"),
        "{message}"
    );
    let message = refusal(&with("x", &[]));
    assert!(message.contains("1 to 2^32 positions"), "{message}");
}

#[test]
fn every_value_must_be_finite() {
    let message = refusal(&with("v", &[0.0, 0.0, f64::NAN, 0.0]));
    assert!(
        message.contains("`v` is NaN in slot 2: every value must be finite"),
        "{message}"
    );
    let message = refusal(&with("u", &[1.0, f64::INFINITY, 1.0, 1.0]));
    assert!(message.contains("`u` is inf in slot 1"), "{message}");
}

#[test]
fn positions_must_lie_in_the_tube() {
    for (x, value) in [
        ([0.1, 0.2, 0.3, 1.0], "1"),
        ([-0.25, 0.2, 0.3, 0.4], "-0.25"),
    ] {
        let message = refusal(&with("x", &x));
        let slot = if value == "1" { 3 } else { 0 };
        let want = format!("`x` is {value} in slot {slot}: must lie in the tube [0, 1)");
        assert!(message.contains(&want), "{message}");
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("state.npy");
    std::fs::write(&path, npy(&state())).unwrap();
    let error = read(&path, 0.5).unwrap_err();
    assert!(
        matches!(
            error,
            InitialError::Value {
                column: "x",
                slot: 2,
                ..
            }
        ),
        "{error}"
    );
    let error = read(&path, f64::NAN).unwrap_err();
    assert!(error.to_string().contains("tube length NaN"), "{error}");
}

#[test]
fn positions_must_be_in_cyclic_order_and_distinct() {
    // Rotated: one step down, inside the slots rather than at the wrap.
    assert!(read_bytes(&npy(&with("x", &[0.625, 0.875, 0.125, 0.375]))).is_ok());
    let message = refusal(&with("x", &[0.125, 0.625, 0.375, 0.875]));
    assert!(
        message.contains("`x` is 0.125 in slot 0, below 0.875 in slot 3")
            && message.contains("steps down at slot 2 too"),
        "{message}"
    );
    let message = refusal(&with("x", &[0.125, 0.375, 0.375, 0.875]));
    assert!(
        message.contains("`x` is 0.375 in slots 1 and 2"),
        "{message}"
    );
}

#[test]
fn masses_energies_smoothing_lengths_and_alphas_must_be_in_range() {
    for (column, values, want) in [
        (
            "m",
            [0.25, 0.0, 0.25, 0.25],
            "`m` is 0 in slot 1: must be > 0",
        ),
        (
            "m",
            [0.25, 0.25, -1.0, 0.25],
            "`m` is -1 in slot 2: must be > 0",
        ),
        (
            "u",
            [0.0, 0.0, 0.0, -1e-9],
            "`u` is -0.000000001 in slot 3: must be >= 0",
        ),
        ("h", [0.1, 0.1, 0.0, 0.1], "`h` is 0 in slot 2: must be > 0"),
        (
            "alpha",
            [-0.5, 0.1, 0.1, 0.1],
            "`alpha` is -0.5 in slot 0: must be >= 0",
        ),
    ] {
        let mut columns = state();
        match columns.iter().position(|c| c.0 == column) {
            Some(at) => columns[at] = floats(column, &values),
            None => columns.push(floats(column, &values)),
        }
        let message = refusal(&columns);
        assert!(message.contains(want), "{message}");
    }
}

#[test]
fn ids_must_be_a_permutation() {
    let ids = |dtype: &'static str, values: &[i64]| -> Vec<Column> {
        let bytes = match dtype {
            "<u4" => values
                .iter()
                .flat_map(|&i| (i as u32).to_le_bytes())
                .collect(),
            _ => values.iter().flat_map(|&i| i.to_le_bytes()).collect(),
        };
        let mut columns = state();
        columns.push(("id", dtype, Some(values.len()), bytes));
        columns
    };
    for dtype in ["<u4", "<u8", "<i8"] {
        let read = read_bytes(&npy(&ids(dtype, &[2, 0, 3, 1]))).unwrap();
        assert_eq!(read.id.unwrap(), [2, 0, 3, 1]);
        let message = refusal(&ids(dtype, &[2, 0, 2, 1]));
        assert!(message.contains("`id` is 2 in slots 0 and 2"), "{message}");
        let message = refusal(&ids(dtype, &[0, 1, 2, 4]));
        assert!(message.contains("`id` is 4 in slot 3: the ids must be a permutation of 0..4"));
    }
    let message = refusal(&ids("<i8", &[0, -1, 2, 3]));
    assert!(message.contains("`id` is -1 in slot 1"), "{message}");
    let mut columns = state();
    columns.push(floats("id", &[0.0, 1.0, 2.0, 3.0]));
    assert!(refusal(&columns).contains("('id', '<f8', (4,)) must be an integer array"));
}
