# Sources of persuade::analysis, one per line (merged by union across branches).
