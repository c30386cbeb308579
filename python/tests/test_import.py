import impulso


def test_version_is_the_crate_version():
    assert impulso.__version__ == "0.1.0"
