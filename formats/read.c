#include "formats/read.h"

#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "formats/cif.h"
#include "formats/lines.h"
#include "formats/pdb.h"
#include "formats/xyz.h"

static int ends_with(const char *s, size_t n, const char *suffix)
{
    size_t k = strlen(suffix);
    return n >= k && strncasecmp(s + n - k, suffix, k) == 0;
}

const char *mm_read_format_from_name(const char *path)
{
    size_t n = strlen(path);
    if (ends_with(path, n, ".gz"))
        n -= 3;
    if (ends_with(path, n, ".xyzr"))
        return "xyzr";
    if (ends_with(path, n, ".xyz"))
        return "xyz";
    if (ends_with(path, n, ".pdb") || ends_with(path, n, ".ent") || ends_with(path, n, ".pdb1"))
        return "pdb";
    if (ends_with(path, n, ".cif") || ends_with(path, n, ".mmcif"))
        return "cif";
    if (strcmp(path, "-") == 0)
        return "pdb";
    return NULL;
}

/* Counts the numbers on a line (stopping at the first non-number). */
static int count_numbers(const char *s)
{
    int k = 0;
    for (;;) {
        char *end;
        while (*s == ' ' || *s == '\t')
            s++;
        if (!*s)
            return k;
        strtod(s, &end);
        if (end == s || (*end && *end != ' ' && *end != '\t'))
            return k;
        k++;
        s = end;
    }
}

/* Guesses the format from the first non-blank line of the input's first
 * block, which the reader lends without consuming: the input is read only
 * once, so a pipe or FIFO loses nothing. */
static const char *sniff(const char *data, size_t len)
{
    size_t i = 0;
    if (mm_cif_sniff(data, len))
        return "cif";
    while (i < len) {
        size_t j = i;
        while (j < len && data[j] != '\n')
            j++;
        char line[1024];
        size_t n = j - i < sizeof line - 1 ? j - i : sizeof line - 1;
        memcpy(line, data + i, n);
        line[n] = '\0';
        if (n && line[n - 1] == '\r')
            line[n - 1] = '\0';
        const char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p) {
            int k = count_numbers(p);
            if (k == 1 && strchr(p, '.') == NULL)
                return "xyz";
            return k == 4 ? "xyzr" : "pdb";
        }
        i = j + 1;
    }
    return "pdb";
}

/* "+label" (any format; label ids when it is mmCIF) and "cif+label" set
 * the mmCIF option; the rest of the string names the format. */
static const char *split_format(const char *format, mm_cif_options *opt)
{
    static const char suffix[] = "+label";
    size_t n = format ? strlen(format) : 0, k = sizeof suffix - 1;
    opt->label_ids = 0;
    if (n < k || strcmp(format + n - k, suffix))
        return format;
    opt->label_ids = 1;
    return n == k ? NULL : strncmp(format, "cif", 3) == 0 && n == k + 3 ? "cif" : format;
}

int mm_read(const char *path, const char *format, mm_mol **out, mm_err *err)
{
    int rc;
    mm_cif_options copt;
    const char *given = split_format(format, &copt);
    const char *fmt = given ? given : mm_read_format_from_name(path);
    mm_lines *r;
    if ((rc = mm_lines_open(path, &r, err)))
        return rc;
    /* Standard input is PDB unless told, or unless it opens an mmCIF block. */
    int stdin_pdb = !given && strcmp(path, "-") == 0;
    if (!fmt || stdin_pdb) {
        const char *data;
        size_t len;
        if ((rc = mm_lines_peek(r, &data, &len, err))) {
            mm_lines_close(r);
            return rc;
        }
        fmt = stdin_pdb ? (mm_cif_sniff(data, len) ? "cif" : "pdb") : sniff(data, len);
    }
    if (strcmp(fmt, "pdb") == 0)
        rc = mm_pdb_read_lines(r, out, err);
    else if (strcmp(fmt, "cif") == 0)
        rc = mm_cif_read_lines(r, &copt, out, err);
    else if (strcmp(fmt, "xyz") == 0)
        rc = mm_xyz_read_lines(r, out, err);
    else if (strcmp(fmt, "xyzr") == 0)
        rc = mm_xyzr_read_lines(r, out, err);
    else
        rc = mm_err_set(err, MM_EINVAL, "%s: unknown format '%s' (pdb, cif, xyz, xyzr)", path, fmt);
    mm_lines_close(r);
    return rc;
}
