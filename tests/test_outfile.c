/* formats/outfile: where the bytes of an output go (regular file through a
 * temporary, symbolic link to its target, device directly), kept modes, the
 * errors of a full device (a private node made with mknod, never the
 * system's), and what the hooks hear. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include "formats/outfile.h"
#include "tests/check.h"

static char tmpdir[64];

static const char *at(const char *name)
{
    static char buf[4][256];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmpdir, name);
    return buf[k];
}

static int write_all(const char *path, const char *text, const mm_outfile_hooks *h, mm_err *err)
{
    mm_outfile o;
    int rc = mm_outfile_open(path, 0, h, &o, err);
    if (rc)
        return rc;
    rc = mm_outfile_write(&o, text, strlen(text), err);
    if (rc) {
        mm_outfile_discard(&o);
        return rc;
    }
    return mm_outfile_commit(&o, err);
}

static int slurp_is(const char *path, const char *want)
{
    char buf[256] = {0};
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    return n == strlen(want) && !memcmp(buf, want, n);
}

static int count_tmp(void)
{
    char cmd[256];
    snprintf(cmd, sizeof cmd, "ls -a '%s' | grep -c tmp > '%s/.count'", tmpdir, tmpdir);
    if (system(cmd) < 0)
        return -1;
    snprintf(cmd, sizeof cmd, "%s/.count", tmpdir);
    FILE *f = fopen(cmd, "r");
    int n = -1;
    if (f && fscanf(f, "%d", &n) != 1)
        n = -1;
    if (f)
        fclose(f);
    unlink(cmd);
    return n;
}

static void test_regular_and_modes(void)
{
    mm_err err;
    struct stat st;
    FILE *f = fopen(at("old.txt"), "w");
    fputs("old\n", f);
    fclose(f);
    chmod(at("old.txt"), 0600);
    CHECK_INT(write_all(at("old.txt"), "new\n", NULL, &err), MM_OK);
    CHECK(slurp_is(at("old.txt"), "new\n"));
    CHECK(stat(at("old.txt"), &st) == 0 && (st.st_mode & 07777) == 0600);
    mode_t mask = umask(027);
    CHECK_INT(write_all(at("fresh.txt"), "x", NULL, &err), MM_OK);
    umask(mask);
    CHECK(stat(at("fresh.txt"), &st) == 0 && (st.st_mode & 07777) == 0640);
    CHECK_INT(write_all(tmpdir, "x", NULL, &err), MM_EIO);
    CHECK(strstr(err.msg, "Is a directory") != NULL);
    CHECK_INT(count_tmp(), 0);
}

static void test_links(void)
{
    mm_err err;
    struct stat st;
    mkdir(at("sub"), 0755);
    CHECK(symlink("sub/t.txt", at("link.txt")) == 0);
    CHECK_INT(write_all(at("link.txt"), "through\n", NULL, &err), MM_OK);
    CHECK(lstat(at("link.txt"), &st) == 0 && S_ISLNK(st.st_mode));
    CHECK(slurp_is(at("sub/t.txt"), "through\n"));
    CHECK(symlink("link.txt", at("link2.txt")) == 0);
    chmod(at("sub/t.txt"), 0604);
    CHECK_INT(write_all(at("link2.txt"), "twice\n", NULL, &err), MM_OK);
    CHECK(slurp_is(at("sub/t.txt"), "twice\n"));
    CHECK(stat(at("sub/t.txt"), &st) == 0 && (st.st_mode & 07777) == 0604);
    CHECK(symlink("loop.txt", at("loop.txt")) == 0);
    CHECK_INT(write_all(at("loop.txt"), "x", NULL, &err), MM_EIO);
}

static void test_devices(void)
{
    mm_err err;
    struct stat st;
    if (mknod(at("full"), S_IFCHR | 0666, makedev(1, 7)) != 0 ||
        mknod(at("null"), S_IFCHR | 0666, makedev(1, 3)) != 0) {
        fprintf(stderr, "skipped: mknod: %s\n", strerror(errno));
        return;
    }
    CHECK_INT(write_all(at("null"), "gone\n", NULL, &err), MM_OK);
    CHECK(stat(at("null"), &st) == 0 && S_ISCHR(st.st_mode));
    CHECK_INT(write_all(at("full"), "no room\n", NULL, &err), MM_EIO);
    CHECK_MSG(strstr(err.msg, "full: write error: No space left on device") != NULL, "%s",
              err.msg);
    CHECK(stat(at("full"), &st) == 0 && S_ISCHR(st.st_mode));
}

typedef struct heard {
    int created, committed, removed;
    char tmp[256];
} heard;

static void on_created(void *ctx, const char *tmp, const char *target)
{
    heard *h = ctx;
    (void)target;
    h->created++;
    snprintf(h->tmp, sizeof h->tmp, "%s", tmp);
}

static int on_commit(void *ctx, const char *tmp, const char *target, mm_err *err)
{
    (void)tmp;
    (void)target;
    (void)err;
    ((heard *)ctx)->committed++;
    return MM_OK;
}

static void on_removed(void *ctx, const char *tmp)
{
    (void)tmp;
    ((heard *)ctx)->removed++;
}

static void test_hooks(void)
{
    heard h;
    memset(&h, 0, sizeof h);
    mm_outfile_hooks hooks = {on_created, on_commit, on_removed, &h};
    mm_err err;
    CHECK_INT(write_all(at("deferred.txt"), "later\n", &hooks, &err), MM_OK);
    CHECK_INT(h.created, 1);
    CHECK_INT(h.committed, 1);
    CHECK(access(at("deferred.txt"), F_OK) != 0);
    CHECK(slurp_is(h.tmp, "later\n"));
    unlink(h.tmp);
    mm_outfile o;
    CHECK_INT(mm_outfile_open(at("dropped.txt"), 1, &hooks, &o, &err), MM_OK);
    CHECK(strstr(mm_outfile_path(&o), "/.dropped.txt.tmp-") && strstr(mm_outfile_path(&o), ".txt"));
    mm_outfile_discard(&o);
    CHECK_INT(h.removed, 1);
    CHECK_INT(count_tmp(), 0);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/mm_test_outfile_XXXXXX");
    if (!mkdtemp(tmpdir))
        return 2;
    RUN(test_regular_and_modes);
    RUN(test_links);
    RUN(test_devices);
    RUN(test_hooks);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmpdir);
    return check_report();
}
