"""The participant's tablet: consent, demographics and each block's questionnaires as a local web page.

`forms` says what a form asks and checks a submission; `steps` turns a session step
into a form and its logged events; `app` is the FastAPI page; `serve` runs it on a
socket (127.0.0.1 unless told otherwise) and `participant` plugs it into the session
runner (`handover session run --forms web`). See docs/forms.md.
"""
