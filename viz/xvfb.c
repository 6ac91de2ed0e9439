/* viz/xvfb.c — start and stop a private Xvfb; see viz/xvfb.h. */
#include "viz/xvfb.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include "core/clock.h"

static const char xvfb_missing[] =
    "Xvfb not found: install it with `apt-get install xvfb`";

void mm_xvfb_opts_default(mm_xvfb_opts *o)
{
    o->width = 1280;
    o->height = 1024;
    o->force = 0;
    o->timeout_s = 10.0;
}

/* Finds an executable named Xvfb on PATH and writes its path into buf. */
static int find_xvfb(char *buf, size_t size)
{
    const char *path = getenv("PATH");
    if (!path || !*path)
        path = "/usr/local/bin:/usr/bin:/bin";
    while (*path) {
        size_t len = strcspn(path, ":");
        if (len > 0 && len + 6 < size) {
            snprintf(buf, size, "%.*s/Xvfb", (int)len, path);
            if (access(buf, X_OK) == 0)
                return 1;
        }
        path += len;
        if (*path == ':')
            path++;
    }
    return 0;
}

/* The first line the server wrote to its log (an unlinked temp file), to
 * explain a failed start. */
static void read_log_line(int fd, char *buf, size_t size)
{
    buf[0] = '\0';
    if (fd < 0 || lseek(fd, 0, SEEK_SET) < 0)
        return;
    ssize_t n = read(fd, buf, size - 1);
    if (n <= 0) {
        buf[0] = '\0';
        return;
    }
    buf[n] = '\0';
    buf[strcspn(buf, "\n")] = '\0';
}

/* Runs in the child: wires the log, then execs Xvfb. */
static void exec_server(const char *exe, int display, int log_fd, int w, int h)
{
    char screen[48], disp[16];
#ifdef __linux__
    /* The server must not outlive us if we crash before mm_xvfb_stop. */
    prctl(PR_SET_PDEATHSIG, SIGTERM);
#endif
    int devnull = open("/dev/null", O_RDWR);
    if (devnull >= 0) {
        dup2(devnull, 0);
        dup2(devnull, 1);
    }
    if (log_fd >= 0)
        dup2(log_fd, 2);
    snprintf(screen, sizeof screen, "%dx%dx24", w, h);
    snprintf(disp, sizeof disp, ":%d", display);
    execl(exe, "Xvfb", disp, "-screen", "0", screen,
          "-nolisten", "tcp", (char *)NULL);
    _exit(127);
}

/* 1 when display d accepts connections on its Unix socket. */
static int socket_ready(int d)
{
    struct sockaddr_un addr;
    memset(&addr, 0, sizeof addr);
    addr.sun_family = AF_UNIX;
    snprintf(addr.sun_path, sizeof addr.sun_path, "/tmp/.X11-unix/X%d", d);
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0)
        return 0;
    int ok = connect(fd, (struct sockaddr *)&addr, sizeof addr) == 0;
    close(fd);
    return ok;
}

/* Waits until the server accepts connections.  Returns 1 when ready, 0 when
 * it died (status set) or the time ran out (status -1). */
static int wait_ready(pid_t pid, int display, double timeout_s, int *status)
{
    double end = mm_clock_now() + timeout_s;
    *status = -1;
    while (mm_clock_now() < end) {
        if (waitpid(pid, status, WNOHANG) == pid)
            return 0;
        if (socket_ready(display))
            return 1;
        usleep(20000);
    }
    *status = -1;
    return 0;
}

static void kill_and_reap(pid_t pid)
{
    kill(pid, SIGTERM);
    for (int i = 0; i < 500; i++) {
        if (waitpid(pid, NULL, WNOHANG) == pid)
            return;
        usleep(10000);
    }
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
}

static int display_in_use(int d)
{
    char path[64];
    struct stat st;
    snprintf(path, sizeof path, "/tmp/.X%d-lock", d);
    if (stat(path, &st) == 0)
        return 1;
    snprintf(path, sizeof path, "/tmp/.X11-unix/X%d", d);
    return stat(path, &st) == 0;
}

static void set_display_env(mm_xvfb *x, int display)
{
    char value[32];
    const char *old = getenv("DISPLAY");
    x->had_display = old != NULL;
    snprintf(x->old_display, sizeof x->old_display, "%s", old ? old : "");
    snprintf(value, sizeof value, ":%d", display);
    setenv("DISPLAY", value, 1);
}

/* Forks a server for display `display` and waits until it is ready. */
static int spawn(mm_xvfb *x, const char *exe, int display,
                 const mm_xvfb_opts *o, mm_err *err)
{
    int status;
    char logname[] = "/tmp/mm-xvfb-log-XXXXXX", line[256];
    int log_fd = mkstemp(logname);
    if (log_fd >= 0)
        unlink(logname);
    pid_t pid = fork();
    if (pid < 0) {
        int e = errno;
        if (log_fd >= 0)
            close(log_fd);
        return mm_err_set(err, MM_EIO, "Xvfb: fork: %s", strerror(e));
    }
    if (pid == 0)
        exec_server(exe, display, log_fd, o->width, o->height);
    int ready = wait_ready(pid, display, o->timeout_s, &status);
    if (!ready) {
        read_log_line(log_fd, line, sizeof line);
        if (log_fd >= 0)
            close(log_fd);
        if (status == -1)
            kill_and_reap(pid);
        return mm_err_set(err, MM_EIO, "Xvfb (%s) :%d did not become ready%s%s",
                          exe, display, line[0] ? ": " : "", line);
    }
    if (log_fd >= 0)
        close(log_fd);
    x->pid = pid;
    x->display = display;
    set_display_env(x, display);
    return MM_OK;
}

int mm_xvfb_start(mm_xvfb *x, const mm_xvfb_opts *opts, mm_err *err)
{
    mm_xvfb_opts o;
    char exe[4096];
    if (!x)
        return mm_err_set(err, MM_EINVAL, "mm_xvfb_start: no handle");
    memset(x, 0, sizeof *x);
    x->display = -1;
    if (opts)
        o = *opts;
    else
        mm_xvfb_opts_default(&o);
    if (o.width < 16 || o.height < 16 || o.width > 16384 || o.height > 16384)
        return mm_err_set(err, MM_EINVAL, "Xvfb: screen size %dx%d out of range",
                          o.width, o.height);
    if (o.timeout_s <= 0)
        o.timeout_s = 10.0;
    const char *cur = getenv("DISPLAY");
    if (!o.force && cur && *cur)
        return MM_OK;
    if (!find_xvfb(exe, sizeof exe))
        return mm_err_set(err, MM_EUNSUP, "%s", xvfb_missing);
    /* Take the first display from :99 up with neither a lock file nor a
     * socket (the X servers' own convention); a server that loses a race for
     * it fails to start, and the next number is tried. */
    int rc = MM_EIO, tries = 0;
    for (int d = 99; d < 99 + 400 && tries < 4; d++) {
        if (display_in_use(d))
            continue;
        tries++;
        rc = spawn(x, exe, d, &o, err);
        if (rc == MM_OK)
            return MM_OK;
    }
    if (tries == 0)
        return mm_err_set(err, MM_EIO, "Xvfb: no free display number in "
                          ":99..:498");
    return rc;
}

int mm_xvfb_stop(mm_xvfb *x, mm_err *err)
{
    (void)err;
    if (!x || x->pid <= 0)
        return MM_OK;
    kill_and_reap(x->pid);
    x->pid = 0;
    x->display = -1;
    if (x->had_display)
        setenv("DISPLAY", x->old_display, 1);
    else
        unsetenv("DISPLAY");
    return MM_OK;
}
