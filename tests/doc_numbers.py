"""Numbers quoted in hand-written prose: find them, and check that each is a setting or a
value that a test compares with its generated file.

A page's prose is its text without the include blocks of generated files (those are checked
verbatim against the files), fenced code blocks and code spans."""
import re

from tether.analysis.markdown import INCLUDE

NUMBER = re.compile(r"(?<![\w.])\d[\d,]*(?:\.\d+)?(?:e[-+]?\d+)?(?!\w)")
FENCED = re.compile(r"^```.*?^```", re.S | re.M)
CODE_SPAN = re.compile(r"`[^`]*`")


def prose(text):
    """The hand-written part of a Markdown page."""
    return CODE_SPAN.sub("", FENCED.sub("", INCLUDE.sub("", text)))


def prose_numbers(text):
    """Every number token of the page's prose, as printed (a trailing comma dropped)."""
    return {m.group(0).rstrip(",") for m in NUMBER.finditer(prose(text))}


def unchecked_numbers(text, settings, checked):
    """The numbers of the prose that are neither settings nor checked values (as printed)."""
    return prose_numbers(text) - set(settings) - set(checked)
