# BROKEN: the document is empty (only this comment)
