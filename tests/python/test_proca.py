"""The Python module (import proca) on a tiny world that python_test.sh
made: PROCA_TEST_WORLD holds d/ (the dataset), m/ (slice 3's map), idx/ (a
thumbnail index of it) and cli.txt (proca localize's submission of the
slice with that index and its defaults)."""
import os
import struct
import subprocess
import sys
import threading
import zlib

import numpy as np
import pytest

import proca

WORLD = os.environ["PROCA_TEST_WORLD"]
SOURCE = os.environ["PROCA_SOURCE_DIR"]
SLICE = 3


def world(*parts):
    return os.path.join(WORLD, *parts)


@pytest.fixture(scope="module")
def queries():
    return proca.queries_from_cmu_slice(world("d"), SLICE)


@pytest.fixture(scope="module")
def localizer():
    reference_map = proca.ReferenceMap.load(world("m"))
    return proca.Localizer(reference_map, proca.Retriever.load(world("idx")), proca.LocalizerConfig())


def write_png(path, rgb):
    """An RGB PNG by hand (no imaging package needed): filter 0 rows, one IDAT."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


# Round trips


def test_a_pose_round_trips_through_quaternion_translation_and_matrix():
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q *= np.sign(q[0])
        t = rng.normal(size=3) * 10
        p = proca.Pose(q, t)
        assert np.allclose(p.qvec, q, atol=1e-12) and np.allclose(p.tvec, t, atol=1e-12)
        m = p.matrix()
        assert m.shape == (4, 4) and np.array_equal(m[3], [0, 0, 0, 1])
        assert np.allclose(m[:3, :3], p.rotation_matrix()) and np.allclose(m[:3, 3], t)
        back = proca.Pose(m)
        assert np.allclose(back.matrix(), m, atol=1e-12)
        assert np.allclose(proca.Pose(m[:3]).matrix(), m, atol=1e-12)
        assert np.allclose(p.projection_center(), -m[:3, :3].T @ t, atol=1e-9)
        assert np.allclose((p.inverse() * p).matrix(), np.eye(4), atol=1e-9)
    # A quaternion that is not unit is normalised, as the C++ Pose does.
    assert np.allclose(proca.Pose([2, 0, 0, 0], [1, 2, 3]).qvec, [1, 0, 0, 0])


def test_an_image_round_trips_through_a_file_and_a_query(tmp_path):
    rgb = np.random.default_rng(5).integers(0, 256, size=(7, 11, 3), dtype=np.uint8)
    write_png(tmp_path / "a.png", rgb)
    read = proca.read_image(tmp_path / "a.png")
    assert read.dtype == np.uint8 and read.shape == (7, 11, 3)
    assert np.array_equal(read, rgb)  # R G B in that order, not OpenCV's B G R
    camera = proca.Camera("PINHOLE", 11, 7, [10, 10, 5.5, 3.5])
    q = proca.Query("a", rgb, camera)
    assert q.has_pixels and np.array_equal(q.image, rgb)
    # A strided view is copied in row order.
    view = np.asarray(rgb[:, ::-1, :])
    assert np.array_equal(proca.Query("b", view, camera).image, view)
    q.image = str(tmp_path / "a.png")
    assert not q.has_pixels and str(q.image) == str(tmp_path / "a.png")


def test_the_slice_and_its_map_are_what_the_cli_sees(queries):
    reference_map = proca.ReferenceMap.load(world("m"))
    assert reference_map.num_images > 0 and reference_map.num_points > 0
    assert len(reference_map.image_names) == reference_map.num_images
    assert len(queries) >= 20
    assert all(q.truth is not None for q in queries)
    camera = queries[0].camera
    assert camera.model in ("PINHOLE", "OPENCV") and camera.width > 0


def test_codes_are_unit_vectors_and_equal_for_a_file_and_its_pixels(queries):
    retriever = proca.Retriever.load(world("idx"))
    assert retriever.method == "tiny" and not retriever.can_rerank
    code = retriever.encode(queries[0].image)
    assert code.dtype == np.float32 and code.shape == (retriever.dimension,)
    assert abs(np.linalg.norm(code) - 1) < 1e-5
    assert np.array_equal(retriever.encode(queries[0].image), code)
    # From pixels, the thumbnail sees the RGB's grey rather than the JPEG's
    # Y channel: nearly the same code.
    from_pixels = retriever.encode(proca.read_image(queries[0].image))
    assert float(code @ from_pixels) > 0.999
    hits = retriever.search(code, 5)
    assert len(hits) == 5 and hits[0][1] >= hits[-1][1]


# The library gives what the command line gives


def test_localize_returns_a_pose_its_covariance_and_candidates(localizer, queries):
    within = 0
    for q in queries[::5]:
        r = localizer.localize(q)
        assert r.name == q.name
        assert len(r.candidates) == 10 and all(c.name for c in r.candidates)
        if r.status != "refined":
            continue
        assert r.success and r.num_inliers >= 12
        assert r.covariance.shape == (6, 6) and np.allclose(r.covariance, r.covariance.T)
        assert np.all(np.linalg.eigvalsh(r.covariance) > 0)
        metres, degrees = proca.pose_error(r.pose, q.truth)
        within += metres < 0.25 and degrees < 2
        assert set(r.seconds) >= {"retrieval", "features", "matching", "total"}
    assert within >= len(queries[::5]) // 2


def test_the_example_writes_the_clis_submission_byte_for_byte(tmp_path):
    out = tmp_path / "python.txt"
    subprocess.run([sys.executable, os.path.join(SOURCE, "examples", "localize.py"), "--map", world("m"),
                    "--dataset", world("d"), "--slice", str(SLICE), "--index", world("idx"), "--out", str(out)],
                   check=True, capture_output=True)
    cli = open(world("cli.txt"), "rb").read()
    assert len(cli.splitlines()) >= 20
    assert out.read_bytes() == cli
    # And it will not write into its inputs.
    inside = subprocess.run([sys.executable, os.path.join(SOURCE, "examples", "localize.py"), "--map", world("m"),
                             "--dataset", world("d"), "--slice", str(SLICE), "--index", world("idx"),
                             "--out", world("m", "poses.txt")], capture_output=True, text=True)
    assert inside.returncode != 0 and "lies in the input" in inside.stderr
    assert not os.path.exists(world("m", "poses.txt"))


def test_two_threads_localize_as_one_does(localizer, queries):
    some = queries[:16]
    pixels = [proca.Query(q.name, proca.read_image(q.image), q.camera, q.camera_key) for q in some]
    for batch in (some, pixels):
        alone = [localizer.localize(q) for q in batch]
        together = [None] * len(batch)

        def work(first):
            for i in range(first, len(batch), 2):
                together[i] = localizer.localize(batch[i])

        threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for a, b in zip(alone, together):
            assert a.status == b.status, a.name
            assert [c.name for c in a.candidates] == [c.name for c in b.candidates]
            if a.pose is not None:
                assert np.array_equal(a.pose.matrix(), b.pose.matrix()), a.name


def test_the_gil_is_released_while_localizing(localizer, queries):
    # Python code keeps running on another thread while a query localizes.
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1

    counter = threading.Thread(target=count)
    counter.start()
    before = ticks
    localizer.localize(queries[1])
    during = ticks - before
    done.set()
    counter.join()
    assert during > 1000


# Bad input


def test_bad_input_raises_an_input_error_naming_the_file(tmp_path, localizer, queries):
    assert issubclass(proca.InputError, ValueError)
    missing = tmp_path / "no-such-map"
    with pytest.raises(proca.InputError, match="no-such-map"):
        proca.ReferenceMap.load(missing)
    with pytest.raises(proca.InputError, match="no-such-index"):
        proca.Retriever.load(tmp_path / "no-such-index")
    text = tmp_path / "notes.jpg"
    text.write_text("not an image\n")
    with pytest.raises(proca.InputError, match="notes.jpg"):
        proca.read_image(text)
    with pytest.raises(proca.InputError, match="slice 99|slice99"):
        proca.queries_from_cmu_slice(world("d"), 99)
    camera = queries[0].camera
    with pytest.raises(proca.InputError, match="uint8"):
        proca.Query("f", np.zeros((4, 4, 3), dtype=np.float32), camera)
    with pytest.raises(proca.InputError, match="H x W x 3"):
        proca.Query("g", np.zeros((4, 4), dtype=np.uint8), camera)
    with pytest.raises(proca.InputError, match="rotation"):
        proca.Pose(np.ones((4, 4)))
    with pytest.raises(proca.InputError, match="zero"):
        proca.Pose([0, 0, 0, 0], [0, 0, 0])
    with pytest.raises(proca.InputError, match="SIMPLE_PINHOLE"):
        proca.Camera("FISH", 10, 10, [1])
    # A query that cannot be read fails alone; its message names the file.
    q = queries[0]
    broken = proca.Query(q.name, text, q.camera)
    r = localizer.localize(broken)
    assert r.status == "failed" and r.pose is None and "notes.jpg" in r.message
