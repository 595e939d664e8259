from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.evaluate_request import EvaluateRequest
from ...models.evaluate_response import EvaluateResponse
from ...models.problem import Problem
from ...models.semantics_kind import SemanticsKind
from ...types import UNSET, File, Response, Unset


def _get_kwargs(
    *,
    body: EvaluateRequest | File | Unset = UNSET,
    semantics: SemanticsKind | Unset = UNSET,
    all_: bool | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}

    params: dict[str, Any] = {}

    json_semantics: str | Unset = UNSET
    if not isinstance(semantics, Unset):
        json_semantics = semantics.value

    params["semantics"] = json_semantics

    params["all"] = all_

    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/evaluate",
        "params": params,
    }

    if isinstance(body, EvaluateRequest):
        _kwargs["json"] = body.to_dict()

        headers["Content-Type"] = "application/json"
    if isinstance(body, File):
        _kwargs["content"] = body.payload
        headers["Content-Type"] = "text/plain"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> EvaluateResponse | Problem | None:
    if response.status_code == 200:
        response_200 = EvaluateResponse.from_dict(response.json())

        return response_200

    if response.status_code == 400:
        response_400 = Problem.from_dict(response.json())

        return response_400

    if response.status_code == 401:
        response_401 = Problem.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Problem.from_dict(response.json())

        return response_403

    if response.status_code == 405:
        response_405 = Problem.from_dict(response.json())

        return response_405

    if response.status_code == 406:
        response_406 = Problem.from_dict(response.json())

        return response_406

    if response.status_code == 413:
        response_413 = Problem.from_dict(response.json())

        return response_413

    if response.status_code == 414:
        response_414 = Problem.from_dict(response.json())

        return response_414

    if response.status_code == 415:
        response_415 = Problem.from_dict(response.json())

        return response_415

    if response.status_code == 422:
        response_422 = Problem.from_dict(response.json())

        return response_422

    if response.status_code == 431:
        response_431 = Problem.from_dict(response.json())

        return response_431

    if response.status_code == 500:
        response_500 = Problem.from_dict(response.json())

        return response_500

    if response.status_code == 503:
        response_503 = Problem.from_dict(response.json())

        return response_503

    if response.status_code == 507:
        response_507 = Problem.from_dict(response.json())

        return response_507

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[EvaluateResponse | Problem]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient,
    body: EvaluateRequest | File | Unset = UNSET,
    semantics: SemanticsKind | Unset = UNSET,
    all_: bool | Unset = UNSET,
) -> Response[EvaluateResponse | Problem]:
    """Evaluates a QBAF (cyclic graphs allowed, solved iteratively) or, with `options`, a MUP-QBAF with a
    MUPCR decision; optionally with explanations. A `text/plain` body is a QBAF in Uncertainpy's
    `.bag` format (`arg(a, 0.5).`, `att(a, b).`, `sup(a, b).`, one per line), evaluated as the JSON
    body of the same arguments and relations with the semantics of `?semantics=`.

     With `Accept: image/svg+xml` (or `text/vnd.graphviz`) the answer is the picture of the evaluated
    framework that `GET /v1/sessions/{id}/graph.svg` draws, its edges coloured by the explanation of
    the decision (`Accept` is negotiated with q-values and wildcards; OpenAPI describes it by the
    response's media types, not as a parameter).

    With API keys on, needs a key of role `robot` or above.

    Args:
        semantics (SemanticsKind | Unset): The semantics a request can name.
        all_ (bool | Unset):
        body (EvaluateRequest): Body of `POST /v1/evaluate`. Example: {'arguments': [{'id': 'r',
            'label': 'Repeat the test'}, {'id': 'not_r', 'label': 'Do not repeat the test'}, {'id':
            'CG4', 'label': 'The robot sometimes fails to measure tests accurately', 'owner':
            'caregiver'}, {'id': 'CG5', 'label': 'Allow retaking tests after failures', 'owner':
            'caregiver'}, {'id': 'CR3', 'label': 'No time to repeat the tests', 'owner':
            'care_recipient'}, {'id': 'T3', 'label': 'Lost balance in the SPPB standing-balance test',
            'owner': 'task'}, {'id': 'T1', 'label': 'Risk of falling detected', 'owner': 'task'}],
            'explain': True, 'options': ['r', 'not_r'], 'preferences': {'care_recipient': {'not_r':
            '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}, 'relations': [{'from': 'CG4',
            'to': 'r', 'type': 'support'}, {'from': 'CG4', 'to': 'not_r', 'type': 'attack'}, {'from':
            'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type': 'attack'},
            {'from': 'CR3', 'to': 'r', 'type': 'attack'}, {'from': 'CR3', 'to': 'not_r', 'type':
            'support'}, {'from': 'T3', 'to': 'T1', 'type': 'support'}, {'from': 'T1', 'to': 'r',
            'type': 'attack'}, {'from': 'T1', 'to': 'not_r', 'type': 'support'}]}.
        body (File): A QBAF in Uncertainpy's `.bag` format, UTF-8: `arg(NAME, SCORE)`, `att(FROM,
            TO)` and
            `sup(FROM, TO)`, one statement per line, each optionally ended by `.`; `%` starts a
            comment.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[EvaluateResponse | Problem]
    """

    kwargs = _get_kwargs(
        body=body,
        semantics=semantics,
        all_=all_,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient,
    body: EvaluateRequest | File | Unset = UNSET,
    semantics: SemanticsKind | Unset = UNSET,
    all_: bool | Unset = UNSET,
) -> EvaluateResponse | Problem | None:
    """Evaluates a QBAF (cyclic graphs allowed, solved iteratively) or, with `options`, a MUP-QBAF with a
    MUPCR decision; optionally with explanations. A `text/plain` body is a QBAF in Uncertainpy's
    `.bag` format (`arg(a, 0.5).`, `att(a, b).`, `sup(a, b).`, one per line), evaluated as the JSON
    body of the same arguments and relations with the semantics of `?semantics=`.

     With `Accept: image/svg+xml` (or `text/vnd.graphviz`) the answer is the picture of the evaluated
    framework that `GET /v1/sessions/{id}/graph.svg` draws, its edges coloured by the explanation of
    the decision (`Accept` is negotiated with q-values and wildcards; OpenAPI describes it by the
    response's media types, not as a parameter).

    With API keys on, needs a key of role `robot` or above.

    Args:
        semantics (SemanticsKind | Unset): The semantics a request can name.
        all_ (bool | Unset):
        body (EvaluateRequest): Body of `POST /v1/evaluate`. Example: {'arguments': [{'id': 'r',
            'label': 'Repeat the test'}, {'id': 'not_r', 'label': 'Do not repeat the test'}, {'id':
            'CG4', 'label': 'The robot sometimes fails to measure tests accurately', 'owner':
            'caregiver'}, {'id': 'CG5', 'label': 'Allow retaking tests after failures', 'owner':
            'caregiver'}, {'id': 'CR3', 'label': 'No time to repeat the tests', 'owner':
            'care_recipient'}, {'id': 'T3', 'label': 'Lost balance in the SPPB standing-balance test',
            'owner': 'task'}, {'id': 'T1', 'label': 'Risk of falling detected', 'owner': 'task'}],
            'explain': True, 'options': ['r', 'not_r'], 'preferences': {'care_recipient': {'not_r':
            '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}, 'relations': [{'from': 'CG4',
            'to': 'r', 'type': 'support'}, {'from': 'CG4', 'to': 'not_r', 'type': 'attack'}, {'from':
            'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type': 'attack'},
            {'from': 'CR3', 'to': 'r', 'type': 'attack'}, {'from': 'CR3', 'to': 'not_r', 'type':
            'support'}, {'from': 'T3', 'to': 'T1', 'type': 'support'}, {'from': 'T1', 'to': 'r',
            'type': 'attack'}, {'from': 'T1', 'to': 'not_r', 'type': 'support'}]}.
        body (File): A QBAF in Uncertainpy's `.bag` format, UTF-8: `arg(NAME, SCORE)`, `att(FROM,
            TO)` and
            `sup(FROM, TO)`, one statement per line, each optionally ended by `.`; `%` starts a
            comment.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        EvaluateResponse | Problem
    """

    return sync_detailed(
        client=client,
        body=body,
        semantics=semantics,
        all_=all_,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient,
    body: EvaluateRequest | File | Unset = UNSET,
    semantics: SemanticsKind | Unset = UNSET,
    all_: bool | Unset = UNSET,
) -> Response[EvaluateResponse | Problem]:
    """Evaluates a QBAF (cyclic graphs allowed, solved iteratively) or, with `options`, a MUP-QBAF with a
    MUPCR decision; optionally with explanations. A `text/plain` body is a QBAF in Uncertainpy's
    `.bag` format (`arg(a, 0.5).`, `att(a, b).`, `sup(a, b).`, one per line), evaluated as the JSON
    body of the same arguments and relations with the semantics of `?semantics=`.

     With `Accept: image/svg+xml` (or `text/vnd.graphviz`) the answer is the picture of the evaluated
    framework that `GET /v1/sessions/{id}/graph.svg` draws, its edges coloured by the explanation of
    the decision (`Accept` is negotiated with q-values and wildcards; OpenAPI describes it by the
    response's media types, not as a parameter).

    With API keys on, needs a key of role `robot` or above.

    Args:
        semantics (SemanticsKind | Unset): The semantics a request can name.
        all_ (bool | Unset):
        body (EvaluateRequest): Body of `POST /v1/evaluate`. Example: {'arguments': [{'id': 'r',
            'label': 'Repeat the test'}, {'id': 'not_r', 'label': 'Do not repeat the test'}, {'id':
            'CG4', 'label': 'The robot sometimes fails to measure tests accurately', 'owner':
            'caregiver'}, {'id': 'CG5', 'label': 'Allow retaking tests after failures', 'owner':
            'caregiver'}, {'id': 'CR3', 'label': 'No time to repeat the tests', 'owner':
            'care_recipient'}, {'id': 'T3', 'label': 'Lost balance in the SPPB standing-balance test',
            'owner': 'task'}, {'id': 'T1', 'label': 'Risk of falling detected', 'owner': 'task'}],
            'explain': True, 'options': ['r', 'not_r'], 'preferences': {'care_recipient': {'not_r':
            '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}, 'relations': [{'from': 'CG4',
            'to': 'r', 'type': 'support'}, {'from': 'CG4', 'to': 'not_r', 'type': 'attack'}, {'from':
            'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type': 'attack'},
            {'from': 'CR3', 'to': 'r', 'type': 'attack'}, {'from': 'CR3', 'to': 'not_r', 'type':
            'support'}, {'from': 'T3', 'to': 'T1', 'type': 'support'}, {'from': 'T1', 'to': 'r',
            'type': 'attack'}, {'from': 'T1', 'to': 'not_r', 'type': 'support'}]}.
        body (File): A QBAF in Uncertainpy's `.bag` format, UTF-8: `arg(NAME, SCORE)`, `att(FROM,
            TO)` and
            `sup(FROM, TO)`, one statement per line, each optionally ended by `.`; `%` starts a
            comment.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[EvaluateResponse | Problem]
    """

    kwargs = _get_kwargs(
        body=body,
        semantics=semantics,
        all_=all_,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient,
    body: EvaluateRequest | File | Unset = UNSET,
    semantics: SemanticsKind | Unset = UNSET,
    all_: bool | Unset = UNSET,
) -> EvaluateResponse | Problem | None:
    """Evaluates a QBAF (cyclic graphs allowed, solved iteratively) or, with `options`, a MUP-QBAF with a
    MUPCR decision; optionally with explanations. A `text/plain` body is a QBAF in Uncertainpy's
    `.bag` format (`arg(a, 0.5).`, `att(a, b).`, `sup(a, b).`, one per line), evaluated as the JSON
    body of the same arguments and relations with the semantics of `?semantics=`.

     With `Accept: image/svg+xml` (or `text/vnd.graphviz`) the answer is the picture of the evaluated
    framework that `GET /v1/sessions/{id}/graph.svg` draws, its edges coloured by the explanation of
    the decision (`Accept` is negotiated with q-values and wildcards; OpenAPI describes it by the
    response's media types, not as a parameter).

    With API keys on, needs a key of role `robot` or above.

    Args:
        semantics (SemanticsKind | Unset): The semantics a request can name.
        all_ (bool | Unset):
        body (EvaluateRequest): Body of `POST /v1/evaluate`. Example: {'arguments': [{'id': 'r',
            'label': 'Repeat the test'}, {'id': 'not_r', 'label': 'Do not repeat the test'}, {'id':
            'CG4', 'label': 'The robot sometimes fails to measure tests accurately', 'owner':
            'caregiver'}, {'id': 'CG5', 'label': 'Allow retaking tests after failures', 'owner':
            'caregiver'}, {'id': 'CR3', 'label': 'No time to repeat the tests', 'owner':
            'care_recipient'}, {'id': 'T3', 'label': 'Lost balance in the SPPB standing-balance test',
            'owner': 'task'}, {'id': 'T1', 'label': 'Risk of falling detected', 'owner': 'task'}],
            'explain': True, 'options': ['r', 'not_r'], 'preferences': {'care_recipient': {'not_r':
            '+', 'r': '-'}, 'caregiver': {'not_r': '-', 'r': '+'}}, 'relations': [{'from': 'CG4',
            'to': 'r', 'type': 'support'}, {'from': 'CG4', 'to': 'not_r', 'type': 'attack'}, {'from':
            'CG5', 'to': 'r', 'type': 'support'}, {'from': 'CG5', 'to': 'not_r', 'type': 'attack'},
            {'from': 'CR3', 'to': 'r', 'type': 'attack'}, {'from': 'CR3', 'to': 'not_r', 'type':
            'support'}, {'from': 'T3', 'to': 'T1', 'type': 'support'}, {'from': 'T1', 'to': 'r',
            'type': 'attack'}, {'from': 'T1', 'to': 'not_r', 'type': 'support'}]}.
        body (File): A QBAF in Uncertainpy's `.bag` format, UTF-8: `arg(NAME, SCORE)`, `att(FROM,
            TO)` and
            `sup(FROM, TO)`, one statement per line, each optionally ended by `.`; `%` starts a
            comment.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        EvaluateResponse | Problem
    """

    return (
        await asyncio_detailed(
            client=client,
            body=body,
            semantics=semantics,
            all_=all_,
        )
    ).parsed
