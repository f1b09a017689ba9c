# view.inc - what the live view's scenarios share (sourced, not run).
#
# url_of FILE PROG: the URL PROG printed to FILE ("PROG: view: URL ..."),
# waited for up to 30 s (the program prints it before its run begins).
url_of() {
    i=0
    while [ $i -lt 300 ]; do
        u=$(sed -n "s/^$2: view: \([^ ]*\).*/\1/p" "$1")
        [ -n "$u" ] && { echo "$u"; return 0; }
        sleep 0.1
        i=$((i + 1))
    done
    return 1
}
