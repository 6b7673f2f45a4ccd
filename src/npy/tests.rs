//! The format: every version and shape read, numpy's own bytes, and each refusal.

use super::*;

/// A field of `<f8` values and its bytes.
fn floats(name: &str, values: &[f64]) -> (Field, Vec<u8>) {
    let bytes = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    (Field::array(name, Dtype::Float64, values.len()), bytes)
}

fn columns() -> Vec<(Field, Vec<u8>)> {
    vec![
        floats("x", &[0.125, 0.375, 0.625, 0.875]),
        floats("v", &[0.0, -0.5, 0.5, 1.0]),
    ]
}

/// Writes `bytes` to a file and opens it.
fn open_bytes(bytes: &[u8]) -> Result<Header, NpyError> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.npy");
    std::fs::write(&path, bytes).unwrap();
    open(&path).map(|(_, header)| header)
}

fn refusal(dictionary: &str) -> String {
    let data: Vec<u8> = columns().into_iter().flat_map(|(_, b)| b).collect();
    open_bytes(&file(1, dictionary, &data).unwrap())
        .unwrap_err()
        .to_string()
}

#[test]
fn numpy_s_own_bytes_are_written() {
    // `np.save` of a record with two <f8 arrays of 4 (numpy 2.4): 64 bytes of header.
    let bytes = record_file(1, &columns(), false).unwrap();
    let expected = "{'descr': [('x', '<f8', (4,)), ('v', '<f8', (4,))], 'fortran_order': \
                    False, 'shape': (), }";
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let length = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((PREAMBLE_V1 + length) % 64, 0);
    let text = std::str::from_utf8(&bytes[PREAMBLE_V1..PREAMBLE_V1 + length]).unwrap();
    assert_eq!(text.trim_end(), expected);
    assert!(text.ends_with(" \n"));
    assert_eq!(bytes.len(), PREAMBLE_V1 + length + 64);
}

/// Versions 2.0 and 3.0, shape `(1,)`, every dtype, a quoted name, no padding.
#[test]
fn every_version_shape_and_dtype_reads() {
    let mut all = vec![
        (Field::scalar("name", Dtype::Bytes(5)), b"sod\0\0".to_vec()),
        (
            Field::scalar("count", Dtype::Unsigned64),
            vec![7, 0, 0, 0, 0, 0, 0, 0],
        ),
        (Field::array("flags", Dtype::Byte, 3), vec![1, 2, 3]),
        (Field::array("id", Dtype::Signed64, 1), vec![0; 8]),
        (Field::array("ticks", Dtype::Unsigned32, 2), vec![0; 8]),
    ];
    all.extend(columns());
    for version in [1, 2, 3] {
        for one_element in [false, true] {
            let header = open_bytes(&record_file(version, &all, one_element).unwrap()).unwrap();
            assert_eq!(header.version, version);
            assert_eq!(header.fields.len(), 7);
            assert_eq!(header.offset_of("x"), Some(5 + 8 + 3 + 8 + 8));
            assert_eq!(header.field("v").unwrap().count, Some(4));
            let prefix = if version == 1 { 10 } else { 12 };
            assert_eq!(header.data_offset % 64, 0, "{version} {prefix}");
        }
    }
    let quoted = record_dictionary(&[columns()[0].0.clone()], false).replace("'x'", "\"it's\"");
    let data = &columns()[0].1;
    let header = open_bytes(&file(1, &quoted, data).unwrap()).unwrap();
    assert_eq!(header.fields[0].name, "it's");
    // Unpadded: a 16-bit length that is not the padded one.
    let plain = record_dictionary(&[columns()[0].0.clone()], false) + "\n";
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((plain.len() as u16).to_le_bytes());
    bytes.extend(plain.as_bytes());
    bytes.extend(data);
    assert_eq!(
        open_bytes(&bytes).unwrap().data_offset,
        10 + plain.len() as u64
    );
}

#[test]
fn dtypes_shapes_and_headers_not_read_are_named() {
    let good = record_dictionary(
        &columns().into_iter().map(|c| c.0).collect::<Vec<_>>(),
        false,
    );
    for (dtype, shown) in ["<f4", ">f8", "|O", "|V8", "<c16"].map(|d| (d, format!("`{d}`"))) {
        let text = good.replacen("'<f8'", &format!("'{dtype}'"), 1);
        let message = refusal(&text);
        assert!(
            message.contains(&format!("field `x` has dtype {shown}")),
            "{message}"
        );
    }
    let message = refusal(&good.replace("(4,))]", "(2, 2))]"));
    assert!(
        message.contains("field `v` has dtype `<f8, shape (2, 2)`"),
        "{message}"
    );
    for (from, to, said) in [
        (
            "[('x'",
            "{'names': ['x'], 'formats': ['<f8'], 'offsets': [0]}, 'x': [('x'",
            "keys",
        ),
        ("False", "True", "Fortran-ordered"),
        ("'shape': ()", "'shape': (2,)", "shape () or (1,)"),
        ("('v'", "('x'", "two fields are named `x`"),
        ("('v', '<f8', (4,))", "'v'", "is not a tuple"),
        (
            "('v', '<f8', (4,))",
            "(1, '<f8')",
            "does not start with a field name",
        ),
        ("(4,))]", "(4,)", "neither `,` nor `)`"),
    ] {
        let message = refusal(&good.replacen(from, to, 1));
        assert!(message.contains(said), "{from} -> {to}: {message}");
    }
    let message = refusal(
        "{'descr': {'names': ['x'], 'formats': ['<f8'], 'offsets': [8]}, \
         'fortran_order': False, 'shape': (), }",
    );
    assert!(message.contains("'descr' is {'names'"), "{message}");
    let message = refusal("['not', 'a', 'dictionary']");
    assert!(message.contains("not a dictionary"), "{message}");
    let deep = good.replace(
        "(4,)",
        "((((((((((((((((((4,),),),),),),),),),),),),),),),),),)",
    );
    assert!(refusal(&deep).contains("nested deeper"));
}

#[test]
fn a_file_of_the_wrong_length_or_preamble_is_refused() {
    let bytes = record_file(1, &columns(), false).unwrap();
    for cut in [
        &bytes[..bytes.len() - 1],
        &[bytes.as_slice(), &[0]].concat()[..],
    ] {
        let message = open_bytes(cut).unwrap_err().to_string();
        assert!(message.contains("but its header describes"), "{message}");
        assert!(message.contains("truncated"), "{message}");
    }
    let message = open_bytes(&bytes[..50]).unwrap_err().to_string();
    assert!(message.contains("runs past the end"), "{message}");
    assert!(matches!(
        open_bytes(&bytes[..6]),
        Err(NpyError::TooShort { bytes: 6 })
    ));
    assert!(matches!(
        open_bytes(&bytes[..11]),
        Err(NpyError::HeaderPastEnd { .. })
    ));
    let v2 = record_file(2, &columns(), false).unwrap();
    assert!(matches!(
        open_bytes(&v2[..11]),
        Err(NpyError::TooShort { bytes: 11 })
    ));
    assert!(matches!(
        open_bytes(b"PK\x03\x04 not an npy"),
        Err(NpyError::Magic)
    ));
    let mut other = bytes.clone();
    other[6] = 4;
    let message = open_bytes(&other).unwrap_err().to_string();
    assert!(message.contains("NPY version 4.0"), "{message}");
    let mut v3 = record_file(3, &columns(), false).unwrap();
    v3[14] = 0xff;
    assert!(matches!(open_bytes(&v3), Err(NpyError::Encoding)));
    let huge = "{'descr': [('x', '<f8', (3000000000000000000,))], 'fortran_order': False, \
                'shape': (), }";
    assert!(matches!(
        open_bytes(&file(1, huge, &[]).unwrap()),
        Err(NpyError::Oversized)
    ));
    let long = "x".repeat(70_000);
    assert!(matches!(header(1, &long), Err(NpyError::HeaderTooLong(_))));
    assert_eq!(header(2, &long).unwrap().len() % 64, 0);
    let missing = std::path::Path::new("/nonexistent/a.npy");
    assert!(matches!(
        open(missing),
        Err(NpyError::Io { action: "open", .. })
    ));
}
