/* viz/xvfb.c — start and stop a private Xvfb; see viz/xvfb.h. */
#include "viz/xvfb.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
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

/* Runs in the child: wires the log and the display pipe, then execs Xvfb.
 * `-displayfd` makes the server choose a free display itself (it binds the
 * display's sockets, which fails atomically when another server holds
 * them) and write the number to that pipe once it accepts connections, so
 * two of us starting at once never share one. */
static void exec_server(const char *exe, int pipe_fd, int log_fd, int w, int h)
{
    char screen[48], fdarg[16];
#ifdef __linux__
    /* The server must not outlive us if we crash before mm_xvfb_stop. */
    prctl(PR_SET_PDEATHSIG, SIGTERM);
#endif
    if (pipe_fd < 3)
        pipe_fd = fcntl(pipe_fd, F_DUPFD, 3);
    int devnull = open("/dev/null", O_RDWR);
    if (devnull >= 0) {
        dup2(devnull, 0);
        dup2(devnull, 1);
    }
    if (log_fd >= 0)
        dup2(log_fd, 2);
    fcntl(pipe_fd, F_SETFD, 0);
    snprintf(screen, sizeof screen, "%dx%dx24", w, h);
    snprintf(fdarg, sizeof fdarg, "%d", pipe_fd);
    execl(exe, "Xvfb", "-displayfd", fdarg, "-screen", "0", screen,
          "-nolisten", "tcp", (char *)NULL);
    _exit(127);
}

/* Reads the display number the server writes to the pipe when it is ready.
 * Returns it, or -1 when the pipe closed without one (the server failed)
 * or the time ran out. */
static int read_display(int fd, double timeout_s)
{
    char buf[32];
    size_t len = 0;
    double end = mm_clock_now() + timeout_s;
    while (len + 1 < sizeof buf) {
        double left = end - mm_clock_now();
        struct pollfd p = {fd, POLLIN, 0};
        if (left <= 0)
            return -1;
        int n = poll(&p, 1, (int)(left * 1000.0) + 1);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return -1;
        ssize_t got = read(fd, buf + len, sizeof buf - 1 - len);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0)
            break;
        len += (size_t)got;
        buf[len] = '\0';
        if (strchr(buf, '\n'))
            break;
    }
    buf[len] = '\0';
    char *endp;
    long d = strtol(buf, &endp, 10);
    if (endp != buf && *endp == '\n' && d >= 0 && d < 65536)
        return (int)d;
    return -1;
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

static void set_display_env(mm_xvfb *x, int display)
{
    char value[32];
    const char *old = getenv("DISPLAY");
    x->had_display = old != NULL;
    snprintf(x->old_display, sizeof x->old_display, "%s", old ? old : "");
    snprintf(value, sizeof value, ":%d", display);
    setenv("DISPLAY", value, 1);
}

static void close_fd(int fd)
{
    if (fd >= 0)
        close(fd);
}

/* Forks a server and waits until it reports its display. */
static int spawn(mm_xvfb *x, const char *exe, const mm_xvfb_opts *o, mm_err *err)
{
    int fds[2];
    char logname[] = "/tmp/mm-xvfb-log-XXXXXX", line[256];
    if (pipe(fds) != 0)
        return mm_err_set(err, MM_EIO, "Xvfb: pipe: %s", strerror(errno));
    fcntl(fds[0], F_SETFD, FD_CLOEXEC);
    fcntl(fds[1], F_SETFD, FD_CLOEXEC);
    int log_fd = mkstemp(logname);
    if (log_fd >= 0)
        unlink(logname);
    pid_t pid = fork();
    if (pid < 0) {
        int e = errno;
        close_fd(log_fd);
        close_fd(fds[0]);
        close_fd(fds[1]);
        return mm_err_set(err, MM_EIO, "Xvfb: fork: %s", strerror(e));
    }
    if (pid == 0)
        exec_server(exe, fds[1], log_fd, o->width, o->height);
    close(fds[1]);
    int display = read_display(fds[0], o->timeout_s);
    close(fds[0]);
    if (display < 0) {
        kill_and_reap(pid);
        read_log_line(log_fd, line, sizeof line);
        close_fd(log_fd);
        return mm_err_set(err, MM_EIO, "Xvfb (%s) did not become ready%s%s",
                          exe, line[0] ? ": " : "", line);
    }
    close_fd(log_fd);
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
    return spawn(x, exe, &o, err);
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
