"""Hostile input to the case base: odd --db files, odd ids, failed writes, imports that must be
all or nothing. Each error is one line (path: what — what to do), exit 2, never a traceback."""

from __future__ import annotations

import os
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from btcbr.casebase import CaseBase
from btcbr.cli import main
from btcbr.core.errors import CaseBaseError
from btcbr.paths import CASES_DIR

ROOT = Path(__file__).resolve().parents[1]
CASES = CASES_DIR


def btcbr(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    """`btcbr ARGS` in a fresh interpreter, as a user runs it."""
    return subprocess.run([sys.executable, "-m", "btcbr.cli", *args], capture_output=True,
                          text=True, timeout=120, cwd=cwd)


def one_line_error(done: subprocess.CompletedProcess[str] | tuple[int, str], *says: str) -> str:
    code, err = (done.returncode, done.stderr) if not isinstance(done, tuple) else done
    assert "Traceback" not in err, err
    assert code == 2, (code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert " — " in lines[0], lines[0]  # says what to do
    for fragment in says:
        assert fragment in lines[0], lines[0]
    return lines[0]


def run_main(capsys, *args: str) -> tuple[int, str]:
    """`btcbr ARGS` in this process (no exception may escape main)."""
    code = main(list(args))
    return code, capsys.readouterr().err



def _make_read_only(path: Path) -> bool:
    """Read-only even for root (chattr +i); False when this machine cannot."""
    if os.geteuid() != 0:
        path.chmod(0o444)
        return True
    if shutil.which("chattr") is None:
        return False
    return subprocess.run(["chattr", "+i", str(path)], capture_output=True).returncode == 0


@pytest.fixture
def read_only(fresh):
    if not _make_read_only(fresh):
        pytest.skip("cannot make a read-only file here")
    yield fresh
    if os.geteuid() == 0:
        subprocess.run(["chattr", "-i", str(fresh)], capture_output=True)
    fresh.chmod(0o644)


# ------------------------------------------------------------------ --db files

def test_db_pointing_at_odd_files(tmp_path, seeded, capsys):
    folder = tmp_path / "folder.db"
    folder.mkdir()
    text = tmp_path / "text.db"
    text.write_text("hello, not a database\n")
    other = tmp_path / "other.db"
    with sqlite3.connect(other) as conn:
        conn.execute("CREATE TABLE invoices (n INTEGER)")
    truncated = tmp_path / "truncated.db"
    truncated.write_bytes(seeded.read_bytes()[:3000])
    newer = tmp_path / "newer.db"
    shutil.copy(seeded, newer)
    with sqlite3.connect(newer) as conn:
        conn.execute("UPDATE btcbr_schema SET version = 99")
    for path, says in ((folder, "is a folder"), (text, "not an SQLite database"),
                       (other, "other tables"), (truncated, "not a btcbr case base"),
                       (newer, "newer btcbr"), (tmp_path / "no" / "x.db", "folder does not")):
        one_line_error(run_main(capsys, "cases", "list", "--db", str(path)), str(path), says)
    one_line_error(btcbr("cases", "list", "--db", str(text)), "not an SQLite database")


def test_damaged_case_base_is_one_line_on_read(fresh):
    """A page in the middle overwritten: the header opens, the reads fail."""
    data = bytearray(fresh.read_bytes())
    for offset in range(8192, len(data) - 4096, 4096):
        data[offset:offset + 1024] = b"\xde\xad\xbe\xef" * 256
    fresh.write_bytes(bytes(data))
    one_line_error(btcbr("cases", "list", "--db", str(fresh)), str(fresh), "damaged")


def test_read_only_case_base_reads_and_refuses_writes(read_only, capsys):
    before = read_only.read_bytes()
    code, err = run_main(capsys, "cases", "list", "--db", str(read_only))
    assert code == 0, err
    for args in (("cases", "remove", "throw-can"),
                 ("cases", "teach", "patrol the kitchen",
                  "Move_to_location kitchen: InvokePathPlanner, Navigation"),
                 ("cases", "import", str(CASES / "bring-book.xml"))):
        one_line_error(run_main(capsys, *args, "--db", str(read_only)), "read-only",
                       str(read_only))
    assert read_only.read_bytes() == before


def test_read_only_write_leaves_the_index_as_stored(read_only):
    cb = CaseBase.open(read_only)
    try:
        with pytest.raises(CaseBaseError, match="read-only"):
            cb.remove("throw-can")
        assert "throw-can" in cb and cb.get("throw-can").id == "throw-can"
    finally:
        cb.close()


READS = (("cases", "list"), ("cases", "show", "bring-book"),
         ("cases", "search", "bring me a book"), ("dot", "bring-book"))


def _unprivileged(argv: list[str], out: Path) -> int:
    """`btcbr ARGV` with permissions that bite: as root (which ignores them) in a forked child
    that has dropped to `nobody`; its stdout and stderr go to `out`."""
    import pwd

    nobody = pwd.getpwnam("nobody")
    pid = os.fork()
    if pid == 0:  # the child: never returns into pytest
        code = 1
        try:
            with out.open("w") as sink:
                os.setgid(nobody.pw_gid)
                os.setuid(nobody.pw_uid)
                sys.stdout = sys.stderr = sink
                code = main(argv)
        finally:
            os._exit(code)
    return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])


def test_read_only_folder_lists_shows_and_searches(seeded, tmp_path, capsys):
    """A case base in a folder nobody may write (file 444, folder 555): the commands that only
    read open it read-only and work; a writing one says read-only in one line; not a byte, nor
    a -wal/-shm file, is written."""
    root = os.geteuid() == 0
    if root:
        try:
            __import__("pwd").getpwnam("nobody")
        except KeyError:
            pytest.skip("running as root and there is no unprivileged user 'nobody' to drop to")
    shared = Path(__import__("tempfile").mkdtemp(prefix="btcbr-ro-"))  # `nobody` may enter
    folder = shared / "library"
    folder.mkdir()
    db = folder / "cases.db"
    shutil.copy(seeded, db)
    for argv in READS:  # imports happen now, as root (the interpreter's home may be private)
        main([*argv, "--db", str(seeded)])
    capsys.readouterr()
    before = db.read_bytes()
    shared.chmod(0o755)
    db.chmod(0o444)
    folder.chmod(0o555)
    try:
        for argv in (*READS, ("cases", "remove", "bring-book")):
            if root:
                out = shared / "out.txt"
                shared.chmod(0o777)  # for nothing but the child's output file
                code = _unprivileged([*argv, "--db", str(db)], out)
                shared.chmod(0o755)
                said = out.read_text()
            else:
                code = main([*argv, "--db", str(db)])
                said = "".join(capsys.readouterr())
            if argv[1:2] == ("remove",):
                assert code == 2 and "read-only" in said and "Traceback" not in said, said
            else:
                assert code == 0, (argv, said)
                assert "bring-book" in said, (argv, said)
        assert db.read_bytes() == before
        assert sorted(p.name for p in folder.iterdir()) == ["cases.db"]
    finally:
        folder.chmod(0o755)
        shutil.rmtree(shared)


# ------------------------------------------------------------------ ids

@pytest.mark.parametrize("case_id", ["", " ", "nope", "é\x01", "../etc/passwd"])
def test_remove_and_show_of_odd_ids(fresh, capsys, case_id):
    for sub in ("remove", "show"):
        one_line_error(run_main(capsys, "cases", sub, case_id, "--db", str(fresh)), "no case")
    assert len(CaseBase.open(fresh)) == len(CaseBase.open(fresh).ids()) == 17


def test_empty_id_is_unknown_not_the_first_case(seeded):
    with CaseBase.open(seeded) as cb, pytest.raises(CaseBaseError, match="no case ''"):
        cb.get("")


def test_remove_a_case_another_refers_to(fresh, capsys):
    one_line_error(run_main(capsys, "cases", "remove", "fetch-book", "--db", str(fresh)),
                   "sub-case of bring-book", "remove those first")
    with CaseBase.open(fresh) as cb:
        assert "fetch-book" in cb


# ------------------------------------------------------------------ import / export

def test_import_folder_with_bad_files_imports_none_and_lists_every_error(fresh, tmp_path):
    folder = tmp_path / "library"
    folder.mkdir()
    good = (CASES / "push-box.xml").read_text(encoding="utf-8")
    (folder / "a-good.xml").write_text(good.replace('ID="push-box"', 'ID="push-box-2"')
                                       .replace("push the box", "shove the box"))
    (folder / "b-truncated.xml").write_text(good[: len(good) // 2])
    (folder / "c-text.xml").write_text("not xml at all")
    (folder / "d-latin1.xml").write_bytes("<CASE>é</CASE>".encode("latin-1"))
    done = btcbr("cases", "import", str(folder), "--db", str(fresh))
    assert done.returncode == 2 and "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    for name in ("b-truncated.xml", "c-text.xml", "d-latin1.xml"):
        assert any(name in line for line in lines), done.stderr
    assert lines[-1] == "btcbr: nothing imported"
    with CaseBase.open(fresh) as cb:
        assert "push-box-2" not in cb and len(cb) == 17


def test_import_resolves_caserefs_in_the_case_base(fresh, capsys):
    """bring-book refers to fetch-book: stored already, so bring-book alone imports."""
    with CaseBase.open(fresh) as cb:
        cb.remove("bring-book")
    code, err = run_main(capsys, "cases", "import", str(CASES / "bring-book.xml"),
                         "--db", str(fresh))
    assert code == 0, err
    with CaseBase.open(fresh) as cb:
        cb.remove("bring-book")
        cb.remove("fetch-book")
    # ...but not to a file beside it that is not imported: the stored case would dangle
    one_line_error(_import_err(capsys, fresh), "fetch-book", "CASEREF")
    code, err = run_main(capsys, "cases", "import", str(CASES / "bring-book.xml"),
                         str(CASES / "fetch-book.xml"), "--db", str(fresh))
    assert code == 0, err


def _import_err(capsys, db: Path) -> tuple[int, str]:
    code, err = run_main(capsys, "cases", "import", str(CASES / "bring-book.xml"),
                         "--db", str(db))
    lines = err.strip().splitlines()
    assert lines[-1] == "btcbr: nothing imported"
    return code, "\n".join(lines[:-1])


def test_export_to_unwritable_places(seeded, tmp_path, capsys):
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    for target, says in ((a_file, "cannot create the folder"),
                         (a_file / "sub", "cannot create the folder")):
        one_line_error(run_main(capsys, "cases", "export", str(target), "--db", str(seeded)),
                       says)
    locked = tmp_path / "locked"
    locked.mkdir()
    if not _make_read_only(locked):
        pytest.skip("cannot make a read-only folder here")
    try:
        one_line_error(run_main(capsys, "cases", "export", str(locked), "--db", str(seeded)),
                       "cannot write", str(locked))
    finally:
        if os.geteuid() == 0:
            subprocess.run(["chattr", "-i", str(locked)], capture_output=True)
        locked.chmod(0o755)


def test_default_case_base_folder_that_cannot_be_made(tmp_path):
    """No --db and no $BTCBR_DB: the user data dir; if it cannot be created, say so."""
    blocker = tmp_path / "data"
    blocker.write_text("a file where the data folder should go")
    env = {k: v for k, v in os.environ.items() if k != "BTCBR_DB"}
    env["XDG_DATA_HOME"] = str(blocker)
    done = subprocess.run([sys.executable, "-m", "btcbr.cli", "cases", "list"], env=env,
                          capture_output=True, text=True, timeout=60, cwd=ROOT)
    one_line_error(done, str(blocker / "btcbr"), "BTCBR_DB")


def test_run_against_a_read_only_case_base(read_only, capsys):
    """The robot still serves the command; only the learning is lost, and the log says so. A
    demonstration that cannot be stored ends the run with that reason (not "I could not
    follow that", three times)."""
    before = read_only.read_bytes()
    code = main(["run", "bring me a book", "--db", str(read_only)])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "executed case not retained: the case base is read-only" in out
    code = main(["run", "water the plants", "--answer", "Wait: Wait=1", "--db", str(read_only)])
    out, err = capsys.readouterr()
    assert code == 1 and "Traceback" not in err
    assert "the demonstration cannot be stored: the case base is read-only" in err
    assert "could not follow" not in out
    assert read_only.read_bytes() == before


@pytest.mark.parametrize("edit, says", [
    ("UPDATE cases SET num_subtasks = 'abc' WHERE id = 'push-box'", "num_subtasks is 'abc'"),
    ("UPDATE cases SET usage = 'lots' WHERE id = 'push-box'", "wrong type"),
    ("UPDATE cases SET document = '<CASE/>' WHERE id = 'push-box'", "wrong type"),
    ("UPDATE meta SET value = 'x' WHERE key = 'revision'", "revision is 'x'"),
    ("DROP TABLE cases", "no such table: cases"),
])
def test_case_base_edited_by_hand(fresh, capsys, edit, says):
    """A damaged row is found when it is read (opening reads the packed features, not every
    row): the commands that read it fail in one line; a damaged table or revision fails all."""
    with sqlite3.connect(fresh) as conn:
        conn.execute(edit)
    row_only = edit.startswith("UPDATE cases")
    for args in (("cases", "list"), ("cases", "search", "push the box"),
                 ("cases", "teach", "patrol the kitchen", "Wait: Wait=1")):
        done = run_main(capsys, *args, "--db", str(fresh))
        if row_only and args[1] == "teach":
            assert done[0] == 0 and "Traceback" not in done[1], done
        else:
            one_line_error(done, "damaged", says)
    if "document" in edit or not row_only:
        return
    with sqlite3.connect(fresh) as conn:  # a fresh pack of the features reads every row
        conn.execute("DELETE FROM snapshot")
    one_line_error(run_main(capsys, "cases", "search", "bring a book", "--db", str(fresh)),
                   "damaged")


def test_a_stored_document_that_is_not_rtdl(fresh, capsys):
    with sqlite3.connect(fresh) as conn:
        conn.execute("UPDATE cases SET document = X'00FF' WHERE id = 'push-box'")
    one_line_error(run_main(capsys, "cases", "show", "push-box", "--db", str(fresh)),
                   f"{fresh}#push-box:1:", "not UTF-8")


@pytest.mark.parametrize("text", ["drop = 'the'", "[phrases]\n'a b' = 5", "words = 'x'",
                                  "[words]\ncategories = 5", "related = [1]", "aliases = [1]",
                                  "[plurals]\nmice = 1", "[related]\ng = 'ab'"])
def test_synonyms_file_of_the_wrong_shape(tmp_path, text):
    from btcbr.casebase.vocabulary import load_vocabulary

    path = tmp_path / "synonyms.toml"
    path.write_text(text)
    with pytest.raises(CaseBaseError, match="has the wrong shape — write it as"):
        load_vocabulary(path)


@pytest.mark.parametrize("text", ["features = 'x'",
                                  "[features.category]\nkind = 'string'\nweight = 'heavy'"])
def test_features_file_of_the_wrong_types(tmp_path, text):
    from btcbr.casebase.features import load_schema

    path = tmp_path / "features.toml"
    path.write_text(text)
    with pytest.raises(CaseBaseError, match="wrong type"):
        load_schema(path)
