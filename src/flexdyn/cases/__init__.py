"""Reproductions of the source documents' studies, each returning results and figures.

One module per source: ``cases.book`` (Book 1976), ``cases.gans`` (Gans 2015),
``cases.macchelli`` (Macchelli & Melchiorri), ``cases.wojdakowski`` (Wojdakowski 2015).
"""
