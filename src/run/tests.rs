use super::*;

#[test]
fn an_output_path_that_is_a_file_is_refused_as_such() {
    let file = tempfile::NamedTempFile::new().unwrap();
    match check_output(file.path()) {
        Err(RunError::Output {
            path,
            problem: OutputProblem::NotAFolder,
        }) => assert_eq!(path, file.path()),
        other => panic!("{other:?}"),
    }
    let error = prepare_output(&file.path().join("sub")).unwrap_err();
    assert!(
        matches!(
            error,
            RunError::Output {
                problem: OutputProblem::Create(_),
                ..
            }
        ),
        "{error}"
    );
    assert!(error.to_string().contains("cannot create: "), "{error}");
}
