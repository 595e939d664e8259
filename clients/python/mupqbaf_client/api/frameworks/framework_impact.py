from http import HTTPStatus
from typing import Any
from urllib.parse import quote

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.impact_request import ImpactRequest
from ...models.impact_view import ImpactView
from ...models.problem import Problem
from ...types import UNSET, Response, Unset


def _get_kwargs(
    id: str,
    *,
    body: ImpactRequest,
    label: list[str] | Unset = UNSET,
    limit: int | Unset = UNSET,
    cursor: str | Unset = UNSET,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}

    params: dict[str, Any] = {}

    json_label: list[str] | Unset = UNSET
    if not isinstance(label, Unset):
        json_label = label

    params["label"] = json_label

    params["limit"] = limit

    params["cursor"] = cursor

    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/frameworks/{id}/impact".format(
            id=quote(str(id), safe=""),
        ),
        "params": params,
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> ImpactView | Problem | None:
    if response.status_code == 200:
        response_200 = ImpactView.from_dict(response.json())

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

    if response.status_code == 404:
        response_404 = Problem.from_dict(response.json())

        return response_404

    if response.status_code == 405:
        response_405 = Problem.from_dict(response.json())

        return response_405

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
) -> Response[ImpactView | Problem]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    id: str,
    *,
    client: AuthenticatedClient,
    body: ImpactRequest,
    label: list[str] | Unset = UNSET,
    limit: int | Unset = UNSET,
    cursor: str | Unset = UNSET,
) -> Response[ImpactView | Problem]:
    """Over the stored sessions of framework `id` on revision `from` (newest first, a page at a
    time, optionally only those with the given labels): each one's decision now and carried onto
    `to` (or the candidate), whether it changes and, when it does, the change explanation and
    its sentence; sessions whose state cannot be carried are listed with the problem a migration
    would answer. The first page also compares every activation pattern of the observations on
    both revisions (unless `patterns` is false). Nothing is written.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (str):
        label (list[str] | Unset):
        limit (int | Unset):
        cursor (str | Unset):
        body (ImpactRequest): Body of `POST /v1/frameworks/{id}/impact`: `from` and `to` (two
            revisions of the framework),
            or `candidate` (a framework body as `POST /v1/frameworks` takes, against the latest
            revision). Example: {'candidate': {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label':
            'The ward round is running late', 'owner': 'nurse'}, {'base_score': 0.7, 'id': 'P1',
            'label': 'Fast motion frightens me', 'owner': 'patient'}, {'base_score': 0.3, 'id': 'O1',
            'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id': 'corridor-speed',
            'name': 'Move fast or slow', 'options': [{'id': 'fast', 'label': 'Move fast'}, {'id':
            'slow', 'label': 'Move slowly'}], 'relations': [{'from': 'N1', 'to': 'fast', 'type':
            'support'}, {'from': 'P1', 'to': 'fast', 'type': 'attack'}, {'from': 'P1', 'to': 'slow',
            'type': 'support'}, {'from': 'O1', 'to': 'fast', 'type': 'attack'}], 'tie_policy':
            'prefer:slow', 'users': [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label':
            'Patient'}]}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ImpactView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
        label=label,
        limit=limit,
        cursor=cursor,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    id: str,
    *,
    client: AuthenticatedClient,
    body: ImpactRequest,
    label: list[str] | Unset = UNSET,
    limit: int | Unset = UNSET,
    cursor: str | Unset = UNSET,
) -> ImpactView | Problem | None:
    """Over the stored sessions of framework `id` on revision `from` (newest first, a page at a
    time, optionally only those with the given labels): each one's decision now and carried onto
    `to` (or the candidate), whether it changes and, when it does, the change explanation and
    its sentence; sessions whose state cannot be carried are listed with the problem a migration
    would answer. The first page also compares every activation pattern of the observations on
    both revisions (unless `patterns` is false). Nothing is written.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (str):
        label (list[str] | Unset):
        limit (int | Unset):
        cursor (str | Unset):
        body (ImpactRequest): Body of `POST /v1/frameworks/{id}/impact`: `from` and `to` (two
            revisions of the framework),
            or `candidate` (a framework body as `POST /v1/frameworks` takes, against the latest
            revision). Example: {'candidate': {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label':
            'The ward round is running late', 'owner': 'nurse'}, {'base_score': 0.7, 'id': 'P1',
            'label': 'Fast motion frightens me', 'owner': 'patient'}, {'base_score': 0.3, 'id': 'O1',
            'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id': 'corridor-speed',
            'name': 'Move fast or slow', 'options': [{'id': 'fast', 'label': 'Move fast'}, {'id':
            'slow', 'label': 'Move slowly'}], 'relations': [{'from': 'N1', 'to': 'fast', 'type':
            'support'}, {'from': 'P1', 'to': 'fast', 'type': 'attack'}, {'from': 'P1', 'to': 'slow',
            'type': 'support'}, {'from': 'O1', 'to': 'fast', 'type': 'attack'}], 'tie_policy':
            'prefer:slow', 'users': [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label':
            'Patient'}]}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ImpactView | Problem
    """

    return sync_detailed(
        id=id,
        client=client,
        body=body,
        label=label,
        limit=limit,
        cursor=cursor,
    ).parsed


async def asyncio_detailed(
    id: str,
    *,
    client: AuthenticatedClient,
    body: ImpactRequest,
    label: list[str] | Unset = UNSET,
    limit: int | Unset = UNSET,
    cursor: str | Unset = UNSET,
) -> Response[ImpactView | Problem]:
    """Over the stored sessions of framework `id` on revision `from` (newest first, a page at a
    time, optionally only those with the given labels): each one's decision now and carried onto
    `to` (or the candidate), whether it changes and, when it does, the change explanation and
    its sentence; sessions whose state cannot be carried are listed with the problem a migration
    would answer. The first page also compares every activation pattern of the observations on
    both revisions (unless `patterns` is false). Nothing is written.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (str):
        label (list[str] | Unset):
        limit (int | Unset):
        cursor (str | Unset):
        body (ImpactRequest): Body of `POST /v1/frameworks/{id}/impact`: `from` and `to` (two
            revisions of the framework),
            or `candidate` (a framework body as `POST /v1/frameworks` takes, against the latest
            revision). Example: {'candidate': {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label':
            'The ward round is running late', 'owner': 'nurse'}, {'base_score': 0.7, 'id': 'P1',
            'label': 'Fast motion frightens me', 'owner': 'patient'}, {'base_score': 0.3, 'id': 'O1',
            'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id': 'corridor-speed',
            'name': 'Move fast or slow', 'options': [{'id': 'fast', 'label': 'Move fast'}, {'id':
            'slow', 'label': 'Move slowly'}], 'relations': [{'from': 'N1', 'to': 'fast', 'type':
            'support'}, {'from': 'P1', 'to': 'fast', 'type': 'attack'}, {'from': 'P1', 'to': 'slow',
            'type': 'support'}, {'from': 'O1', 'to': 'fast', 'type': 'attack'}], 'tie_policy':
            'prefer:slow', 'users': [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label':
            'Patient'}]}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ImpactView | Problem]
    """

    kwargs = _get_kwargs(
        id=id,
        body=body,
        label=label,
        limit=limit,
        cursor=cursor,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    id: str,
    *,
    client: AuthenticatedClient,
    body: ImpactRequest,
    label: list[str] | Unset = UNSET,
    limit: int | Unset = UNSET,
    cursor: str | Unset = UNSET,
) -> ImpactView | Problem | None:
    """Over the stored sessions of framework `id` on revision `from` (newest first, a page at a
    time, optionally only those with the given labels): each one's decision now and carried onto
    `to` (or the candidate), whether it changes and, when it does, the change explanation and
    its sentence; sessions whose state cannot be carried are listed with the problem a migration
    would answer. The first page also compares every activation pattern of the observations on
    both revisions (unless `patterns` is false). Nothing is written.

     With API keys on, needs a key of role `admin` or above.

    Args:
        id (str):
        label (list[str] | Unset):
        limit (int | Unset):
        cursor (str | Unset):
        body (ImpactRequest): Body of `POST /v1/frameworks/{id}/impact`: `from` and `to` (two
            revisions of the framework),
            or `candidate` (a framework body as `POST /v1/frameworks` takes, against the latest
            revision). Example: {'candidate': {'arguments': [{'base_score': 0.6, 'id': 'N1', 'label':
            'The ward round is running late', 'owner': 'nurse'}, {'base_score': 0.7, 'id': 'P1',
            'label': 'Fast motion frightens me', 'owner': 'patient'}, {'base_score': 0.3, 'id': 'O1',
            'label': 'An obstacle is in the corridor', 'owner': 'task'}], 'id': 'corridor-speed',
            'name': 'Move fast or slow', 'options': [{'id': 'fast', 'label': 'Move fast'}, {'id':
            'slow', 'label': 'Move slowly'}], 'relations': [{'from': 'N1', 'to': 'fast', 'type':
            'support'}, {'from': 'P1', 'to': 'fast', 'type': 'attack'}, {'from': 'P1', 'to': 'slow',
            'type': 'support'}, {'from': 'O1', 'to': 'fast', 'type': 'attack'}], 'tie_policy':
            'prefer:slow', 'users': [{'id': 'nurse', 'label': 'Nurse'}, {'id': 'patient', 'label':
            'Patient'}]}}.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ImpactView | Problem
    """

    return (
        await asyncio_detailed(
            id=id,
            client=client,
            body=body,
            label=label,
            limit=limit,
            cursor=cursor,
        )
    ).parsed
