import os

import numpy as np
import pytest

from mltcl.errors import ImageIOError
from mltcl.imageio import read_image, read_image_with_meta, write_image
from mltcl.tonemap import linear_to_srgb, srgb_to_linear


def _img(h=6, w=7, seed=1):
    rng = np.random.default_rng(seed)
    img = rng.random((h, w, 3), dtype=np.float32) * 4.0
    img[0, :, :] = 10.0   # distinctive top row
    img[-1, :, :] = 0.25  # distinctive bottom row
    return img


def test_exr_roundtrip_exact_and_metadata(tmp_path):
    img = _img()
    img[1, 1] = [1e-8, 123456.789, -0.5]
    meta = {"mltcl:spp": 64, "mltcl:seconds": 2.5, "mltcl:seed": 7, "mltcl:device": "cpu 0",
            "mltcl:integrator": "mlt", "custom:key": "hello"}
    p = tmp_path / "a.exr"
    write_image(p, img, meta)
    back, attrs = read_image_with_meta(p)
    assert back.dtype == np.float32 and back.shape == img.shape
    np.testing.assert_array_equal(back, img)
    assert attrs["mltcl:spp"] == 64 and isinstance(attrs["mltcl:spp"], int)
    assert attrs["mltcl:seed"] == 7 and isinstance(attrs["mltcl:seed"], int)
    assert attrs["mltcl:seconds"] == pytest.approx(2.5) and isinstance(attrs["mltcl:seconds"], float)
    assert attrs["mltcl:device"] == "cpu 0"
    assert attrs["mltcl:integrator"] == "mlt"
    assert attrs["custom:key"] == "hello"
    # plain reader gives the same array
    np.testing.assert_array_equal(read_image(p), img)
    # no temporary files left behind
    assert sorted(os.listdir(tmp_path)) == ["a.exr"]


def test_exr_overwrite_is_atomic_replace(tmp_path):
    p = tmp_path / "a.exr"
    write_image(p, np.zeros((2, 2, 3), np.float32))
    write_image(p, np.ones((3, 4, 3), np.float32))
    assert read_image(p).shape == (3, 4, 3)
    assert os.listdir(tmp_path) == ["a.exr"]


def test_png_srgb_encoding(tmp_path):
    img = np.full((2, 3, 3), 0.5, np.float32)
    img[0, 0] = [0.0, 1.0, 7.0]      # clip above 1
    img[0, 1] = [np.nan, np.inf, -1.0]  # non-finite -> 0, negative clipped
    p = tmp_path / "a.png"
    write_image(p, img)
    back = read_image(p)
    assert back.shape == (2, 3, 3)
    b8 = np.rint(back * 255).astype(int)
    assert (b8[1] == 188).all()
    assert b8[0, 0].tolist() == [0, 255, 255]
    assert b8[0, 1].tolist() == [0, 0, 0]


def test_jpg_writes(tmp_path):
    for ext in ("jpg", "jpeg"):
        p = tmp_path / f"a.{ext}"
        write_image(p, np.full((8, 8, 3), 0.5, np.float32))
        back = read_image(p)
        assert back.shape == (8, 8, 3)
        assert abs(back.mean() * 255 - 188) < 2


def test_hdr_roundtrip(tmp_path):
    img = _img()
    p = tmp_path / "a.hdr"
    write_image(p, img)
    back = read_image(p)
    assert back.shape == img.shape
    # RGBE: 8-bit mantissas sharing the exponent of the largest channel.
    tol = img.max(axis=2, keepdims=True) / 128.0
    assert (np.abs(back - img) <= tol).all()
    assert (back[0] > 9).all() and (back[-1] < 0.3).all()


def test_pfm_roundtrip_orientation(tmp_path):
    img = _img()
    p = tmp_path / "a.pfm"
    write_image(p, img)
    back = read_image(p)
    np.testing.assert_array_equal(back, img)
    # The file itself follows the PFM convention: the last scanline stored is the top row.
    raw = p.read_bytes()
    w = img.shape[1]
    last = np.frombuffer(raw[-w * 3 * 4:], dtype="<f4" if b"-" in raw[:20] else ">f4")
    np.testing.assert_array_equal(last.reshape(w, 3), img[0])


def test_srgb_curves():
    x = np.linspace(0, 1, 1001)
    np.testing.assert_allclose(srgb_to_linear(linear_to_srgb(x)), x, atol=1e-12)
    assert linear_to_srgb(0.0031308) == pytest.approx(0.0031308 * 12.92)
    assert srgb_to_linear(0.04045) == pytest.approx(0.04045 / 12.92)
    assert round(float(linear_to_srgb(0.5)) * 255) == 188
    assert linear_to_srgb(np.float32(0.5)).dtype == np.float32


def test_bad_extension(tmp_path):
    with pytest.raises(ImageIOError) as e:
        write_image(tmp_path / "a.tiff", np.zeros((2, 2, 3)))
    msg = str(e.value)
    for ext in (".exr", ".png", ".jpg", ".hdr", ".pfm"):
        assert ext in msg
    assert os.listdir(tmp_path) == []


def test_missing_folder(tmp_path):
    d = tmp_path / "nope"
    with pytest.raises(ImageIOError, match="nope"):
        write_image(d / "a.exr", np.zeros((2, 2, 3)))
    assert not d.exists()


def test_bad_shape(tmp_path):
    with pytest.raises(ImageIOError):
        write_image(tmp_path / "a.exr", np.zeros((2, 2)))


def test_missing_file(tmp_path):
    p = tmp_path / "missing.exr"
    with pytest.raises(ImageIOError, match="missing.exr"):
        read_image(p)


def test_unreadable_file(tmp_path):
    p = tmp_path / "garbage.exr"
    p.write_bytes(b"this is not an image at all")
    with pytest.raises(ImageIOError, match="garbage.exr"):
        read_image(p)
    with pytest.raises(ImageIOError):
        read_image_with_meta(p)
